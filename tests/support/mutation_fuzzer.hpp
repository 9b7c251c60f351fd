#pragma once
// The test suite's one mutation fuzzer (fixed seed, no dependencies): case k of a valid
// file is a bit flip, a truncation, a duplicated line or an "interesting number" written
// over a number of the file, in turn. Every parser's fuzz test feeds these to the parser
// and asks for "read or refused with an InputError": never a crash, a hang, another
// exception or a sanitizer report. GRANMIX_FUZZ_CASES=N runs N cases instead of each
// test's default (the sanitizer stage of scripts/test.sh runs 150).
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace granmix::testing {

inline int fuzz_cases(int fallback) {
  const char* env = std::getenv("GRANMIX_FUZZ_CASES");
  return env ? std::max(1, std::atoi(env)) : fallback;
}

class MutationFuzzer {
 public:
  explicit MutationFuzzer(std::uint64_t seed) : state_(seed) {}

  // Mutation `k` of `valid` (the kind cycles with k so every kind is exercised).
  std::string mutate(const std::string& valid, int k) {
    std::string text = valid;
    if (text.empty()) return text;
    switch (k % 4) {
      case 0: text[next() % text.size()] ^= static_cast<char>(1 << (next() % 7)); break;
      case 1: text.resize(next() % text.size()); break;
      case 2: {
        const std::size_t at = text.find('\n', next() % text.size());
        const std::size_t line_start = text.rfind('\n', next() % text.size());
        const std::size_t from = line_start == std::string::npos ? 0 : line_start + 1;
        const std::size_t to = text.find('\n', from);
        if (at != std::string::npos && to != std::string::npos) text.insert(at + 1, text.substr(from, to - from + 1));
        break;
      }
      default: {
        // Overwrite one number of the file (a run of digits, signs, dots and exponents)
        // with a value parsers tend to mishandle.
        static const char* const interesting[] = {
            "nan",  "inf",   "-inf", "0",     "-0",      "1e308", "-1e308", "4.9e-324", "1e-300",
            "-1",   "2147483648", "18446744073709551616", "9223372036854775807", "1e23", "0500",
            "0x10", "",      "1e",   "--1",   "1.7976931348623157e309"};
        const std::size_t start = find_number(text, next() % text.size());
        if (start == std::string::npos) break;
        std::size_t end = start;
        while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.' ||
                                     text[end] == 'e' || text[end] == 'E' || text[end] == '-' || text[end] == '+'))
          ++end;
        text.replace(start, end - start, interesting[next() % (sizeof interesting / sizeof *interesting)]);
      }
    }
    return text;
  }

 private:
  std::uint64_t next() { return (state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; }
  static std::size_t find_number(const std::string& text, std::size_t from) {
    for (std::size_t i = from; i < text.size(); ++i)
      if (std::isdigit(static_cast<unsigned char>(text[i]))) {
        while (i > 0 && (std::isdigit(static_cast<unsigned char>(text[i - 1])) || text[i - 1] == '.' ||
                         text[i - 1] == '-'))
          --i;
        return i;
      }
    return std::string::npos;
  }
  std::uint64_t state_;
};

}  // namespace granmix::testing
