// Reading a trajectory against reading its bytes (issue 14: within 3x of a plain buffered read,
// same process, page cache warm). Usage: granmix_bench_trajectory_read FILE.gsd|FILE.xyz ...
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "granmix/sim/trajectory.hpp"

using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    const std::string path = argv[a];
    const bool gsd = path.size() > 4 && path.substr(path.size() - 4) == ".gsd";
    double plain = 1e300, parsed = 1e300, streamed = 1e300;
    std::size_t bytes = 0, frames = 0, particles = 0;
    for (int rep = 0; rep < 5; ++rep) {  // best of five: the least disturbed run
      auto t0 = Clock::now();
      std::ifstream in(path, std::ios::binary);
      std::vector<char> buffer(1 << 20);
      bytes = 0;
      while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0)
        bytes += static_cast<std::size_t>(in.gcount());
      plain = std::min(plain, std::chrono::duration<double>(Clock::now() - t0).count());
      t0 = Clock::now();
      const auto f = gsd ? granmix::sim::read_gsd_frames(path) : granmix::sim::read_xyz_frames(path);
      parsed = std::min(parsed, std::chrono::duration<double>(Clock::now() - t0).count());
      frames = f.size();
      particles = f.empty() ? 0 : f.front().size();
      if (gsd) {  // frame by frame into one Configuration, as `granmix analyze` reads GSD
        t0 = Clock::now();
        granmix::sim::GsdReader reader(path);
        granmix::sim::Configuration c;
        for (std::uint64_t k = 0; k < reader.frames(); ++k) reader.read(k, c);
        streamed = std::min(streamed, std::chrono::duration<double>(Clock::now() - t0).count());
      }
    }
    std::printf("%s: %zu frames of %zu, %.3g MB: plain read %.3g s, granmix read %.3g s (%.1fx), %.3g particles/s\n",
                path.c_str(), frames, particles, bytes / 1e6, plain, parsed, parsed / plain,
                static_cast<double>(frames * particles) / parsed);
    if (gsd)
      std::printf("%s: streamed frame by frame (GsdReader, as analyze reads): %.3g s (%.1fx the plain read), %.3g particles/s\n",
                  path.c_str(), streamed, streamed / plain, static_cast<double>(frames * particles) / streamed);
  }
  return 0;
}
