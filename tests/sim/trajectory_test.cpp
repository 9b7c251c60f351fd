// Tests of sim-lite/src/trajectory.cpp: the extended-XYZ writer and parser.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/trajectory.hpp"
#include "../support/mutation_fuzzer.hpp"

using namespace granmix;
using namespace granmix::sim;
namespace fs = std::filesystem;

namespace {
std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granmix_trajectory_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}
void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// `cases` mutations of `valid` (tests/support/mutation_fuzzer.hpp), each parsed by `parse`:
// every one must be read or refused with an InputError. Returns the refusals.
template <class Parse>
int fuzz(const std::string& valid, const std::string& path, std::uint64_t seed, int cases, Parse parse) {
  cases = granmix::testing::fuzz_cases(cases);
  granmix::testing::MutationFuzzer fuzzer(seed);
  int refused = 0;
  for (int k = 0; k < cases; ++k) {
    write(path, fuzzer.mutate(valid, k));
    try {
      for (const auto& f : parse(path)) CHECK(f.species.size() == f.x.size());
    } catch (const InputError&) {
      ++refused;
    }
  }
  return refused;
}
Configuration small_state(double time) {
  ModelParameters m;
  FluidOptions o;
  o.N = 20, o.area_fraction = 0.3;
  Configuration c = make_fluid(m, o, 1.0, 3);
  c.time = time;
  return c;
}
}  // namespace

TEST_CASE("frames written and read back are the same doubles", "[trajectory]") {
  const ModelParameters m;
  const std::string path = scratch("two.xyz");
  {
    XyzTrajectoryWriter w(path, m);
    w.write(small_state(0.5));
    w.write(small_state(1.0));
    CHECK(w.frames() == 2);
  }
  const auto frames = read_xyz_frames(path);
  REQUIRE(frames.size() == 2);
  const Configuration ref = small_state(1.0);
  CHECK(frames[1].time == 1.0);
  CHECK(frames[1].Lx == ref.Lx);
  CHECK(frames[1].species == ref.species);
  CHECK(frames[1].x == ref.x);
  CHECK(frames[1].vy == ref.vy);
  // --init reads the last frame.
  CHECK(read_xyz(path, m).time == 1.0);
}

TEST_CASE("a resumed writer cuts the file back to the checkpoint's time, torn tail included", "[trajectory]") {
  const ModelParameters m;
  const std::string path = scratch("resume.xyz");
  {
    XyzTrajectoryWriter w(path, m);
    for (double t : {0.1, 0.2, 0.3}) w.write(small_state(t));
  }
  {
    std::ofstream(path, std::ios::app) << "20\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3\nH 0.1";  // torn
  }
  CHECK_THROWS_AS(read_xyz_frames(path), InputError);
  CHECK(read_xyz_frames(path, true).size() == 3);
  XyzTrajectoryWriter resumed(path, m, 0.2);
  CHECK(resumed.frames() == 2);
  resumed.write(small_state(0.3));
  const auto frames = read_xyz_frames(path);
  REQUIRE(frames.size() == 3);
  CHECK(frames[2].time == 0.3);
}

TEST_CASE("the parser reads columns by their Properties names, in any order", "[trajectory]") {
  const std::string path = scratch("ase.xyz");
  // As ASE writes it: symbols first, then positions, momenta and masses; no velo column.
  write(path,
        "2\n"
        "Lattice=\"10.0 0.0 0.0 0.0 8.0 0.0 0.0 0.0 1.0\" Properties=species:S:1:pos:R:3:masses:R:1:momenta:R:3 "
        "pbc=\"T T F\" energy=-1.5\n"
        "H 1.0 2.0 0.0 0.25 0.5 1.0 0.0\n"
        "He 11.0 -1.0 0.0 1.0 1.0 -2.0 0.0\n");
  const auto f = read_xyz_frames(path);
  REQUIRE(f.size() == 1);
  CHECK(f[0].Lx == 10.0);
  CHECK(f[0].Ly == 8.0);
  CHECK(f[0].species == std::vector<std::uint8_t>{kSmall, kLarge});
  CHECK(f[0].vx[0] == 2.0);   // momenta / masses
  CHECK(f[0].vy[1] == -2.0);
  CHECK(f[0].x[1] == Approx(1.0));  // wrapped into the box
  CHECK(f[0].y[1] == Approx(7.0));
}

TEST_CASE("malformed files name the file, frame, line and field", "[trajectory][errors]") {
  const std::string path = scratch("bad.xyz");
  write(path, "2\nLattice=\"10 1 0 0 8 0 0 0 1\" Properties=species:S:1:pos:R:3\nH 1 1 0\nH 2 2 0\n");
  CHECK_THROWS_WITH(read_xyz_frames(path), Catch::Contains("frame 0, line 2: Lattice: a triclinic box"));
  write(path, "2\nLattice=\"10 0 0 0 8 0 0 0 1\" Properties=species:S:1:pos:R:3\nH 1 1 0\nX 2 2 0\n");
  CHECK_THROWS_WITH(read_xyz_frames(path), Catch::Contains("line 4: species: 'X' is neither S/L"));
  write(path, "2\nLattice=\"10 0 0 0 8 0 0 0 1\" Properties=species:S:1:pos:R:3\nH 1 nan 0\nH 2 2 0\n");
  CHECK_THROWS_WITH(read_xyz_frames(path), Catch::Contains("line 3: pos: 'nan' is not a finite number"));
  write(path, "two\n");
  CHECK_THROWS_WITH(read_xyz_frames(path), Catch::Contains("frame 0, line 1: particle count"));
  write(path, "1\nProperties=species:S:1:pos:R:3\nH 1 1 0\n");
  CHECK_THROWS_WITH(read_xyz_frames(path), Catch::Contains("Lattice: missing"));
}

TEST_CASE("mutated files are refused or read, never a crash", "[trajectory][fuzz]") {
  // A small mutation fuzzer (fixed seed): bit flips, truncations, duplicated lines of a valid file.
  const ModelParameters m;
  const std::string valid = format_xyz_frame(small_state(0.5), m) + format_xyz_frame(small_state(1.0), m);
  CHECK(fuzz(valid, scratch("fuzz.xyz"), 12345, 1000, [](const std::string& p) { return read_xyz_frames(p); }) > 0);
}

TEST_CASE("LAMMPS dumps: columns by name, atoms sorted by id, scaled coordinates, types mapped", "[trajectory][lammps]") {
  const std::string path = scratch("a.dump");
  write(path,
        "ITEM: TIMESTEP\n200\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n1 11\n0 8\n-1 1\n"
        "ITEM: ATOMS xs ys type id vx vy\n0.5 0.25 2 7 1.5 -1\n0.1 0.5 1 3 0.25 0\n");
  const auto f = read_lammps_dump(path, "1=S,2=L", 0.005);
  REQUIRE(f.size() == 1);
  CHECK(f[0].time == Approx(1.0));  // 200 steps of 0.005
  CHECK(f[0].Lx == 10.0);
  CHECK(f[0].species == std::vector<std::uint8_t>{kSmall, kLarge});  // id 3 before id 7
  CHECK(f[0].x[1] == 5.0);
  CHECK(f[0].y[0] == 4.0);
  CHECK(f[0].vx[1] == 1.5);
  CHECK_THROWS_WITH(read_lammps_dump(path, "1=S"), Catch::Contains("type: '2' is not mapped"));
  CHECK_THROWS_WITH(read_lammps_dump(path, "1=X"), Catch::Contains("species = 1=X"));
  write(path, "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 5\n0 5\n0 1\nITEM: ATOMS id x y\n1 0 0\n");
  CHECK_THROWS_WITH(read_lammps_dump(path), Catch::Contains("frame 0, line 9: ATOMS: no 'type' column"));
}

TEST_CASE("mutated LAMMPS dumps are refused or read, never a crash", "[trajectory][lammps][fuzz]") {
  std::string valid;
  for (int k = 0; k < 2; ++k)
    valid += "ITEM: TIMESTEP\n" + std::to_string(k) +
             "\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS pp pp pp\n0 6\n0 6\n-1 1\nITEM: ATOMS id type x y vx vy\n"
             "1 1 0.5 0.5 1 0\n2 2 3 3 0 1\n3 1 5 1 -1 -1\n";
  CHECK(fuzz(valid, scratch("fuzz.dump"), 777, 1000, [](const std::string& p) { return read_lammps_dump(p); }) > 0);
}

TEST_CASE("GSD: frames written and read back, float32 positions in a centred box, resume", "[trajectory][gsd]") {
  const ModelParameters m;
  const std::string path = scratch("two.gsd");
  const Configuration a = small_state(0.5), b = small_state(1.5);
  {
    GsdTrajectoryWriter w(path, m);
    w.write(a);
    w.write(b);
  }
  const auto frames = read_gsd_frames(path);
  REQUIRE(frames.size() == 2);
  CHECK(frames[1].time == 1.5);
  CHECK(frames[0].species == a.species);
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(frames[0].x[k] == Approx(a.x[k]).margin(2e-6 * a.Lx));  // float32 storage
    CHECK(frames[0].vy[k] == Approx(a.vy[k]).epsilon(1e-6).margin(1e-7));
  }
  CHECK(frames[0].Lx == Approx(a.Lx).epsilon(1e-7));
  // Resume after t = 1: the second frame is dropped, the next appended.
  {
    GsdTrajectoryWriter w(path, m, 1.0);
    w.write(small_state(2.5));
  }
  const auto resumed = read_gsd_frames(path);
  REQUIRE(resumed.size() == 2);
  CHECK(resumed[0].time == 0.5);
  CHECK(resumed[1].time == 2.5);
  // More frames than the first index block holds (256 entries, 3 per later frame).
  {
    GsdTrajectoryWriter w(path, m);
    for (int k = 0; k < 120; ++k) w.write(small_state(k));
  }
  const auto many = read_gsd_frames(path);
  REQUIRE(many.size() == 120);
  CHECK(many.back().time == 119.0);
}

TEST_CASE("mutated GSD files are refused or read, never a crash", "[trajectory][gsd][fuzz]") {
  const ModelParameters m;
  const std::string path = scratch("valid.gsd");
  {
    GsdTrajectoryWriter w(path, m);
    w.write(small_state(0.5));
    w.write(small_state(1.0));
  }
  const std::string valid = granmix::read_file(path);
  // Binary: bit flips and truncations (the duplicated-line mutation of the text fuzzer is harmless here).
  CHECK(fuzz(valid, scratch("fuzz.gsd"), 4242, 1000, [](const std::string& p) { return read_gsd_frames(p); }) > 0);
}

TEST_CASE("a start file of other disks than the model's is refused, not simulated at another phi", "[trajectory]") {
  // granmix writes each disk's radius; the file below holds q = 0.476 disks. Read with q = 0.3 they
  // used to be taken as q = 0.3 disks: phi 0.300 silently became 0.277.
  const ModelParameters m;  // q = 0.476
  const std::string path = scratch("q0476.xyz");
  {
    XyzTrajectoryWriter w(path, m);
    w.write(small_state(0.5));
  }
  CHECK(read_xyz(path, m).radius.has_value());
  CHECK((*read_xyz(path, m).radius)[kLarge] == 0.5);
  ModelParameters other = m;
  other.size_ratio = 0.3;
  CHECK_THROWS_WITH(read_xyz(path, other), Catch::Contains("its S disks have radius 0.238") &&
                                               Catch::Contains("q = 0.3") && Catch::Contains("q (sigma_S / sigma_L = 0.476, --q)"));
  // One radius per species: a polydisperse file is not granmix's model.
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto last = text.rfind(" 0.5 L");  // the last L disk's radius
  REQUIRE(last != std::string::npos);
  text.replace(last, 6, " 0.6 L");
  const std::string poly = scratch("poly.xyz");
  std::ofstream(poly) << text;
  CHECK_THROWS_WITH(read_xyz_frames(poly), Catch::Contains("one radius per species"));
  // A file that does not exist is an input error naming it.
  CHECK_THROWS_AS(read_xyz(scratch("missing.xyz"), m), InputError);
}
