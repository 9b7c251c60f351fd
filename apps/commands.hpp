#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace granmix::cli {
// Each register_* adds one subcommand; its callback reports the exit code through set_exit.
void register_predict(CLI::App& app, std::function<void(int)> set_exit);
void register_cooling(CLI::App& app, std::function<void(int)> set_exit);
void register_sample(CLI::App& app, std::function<void(int)> set_exit);
void register_scan(CLI::App& app, std::function<void(int)> set_exit);
void register_fit(CLI::App& app, std::function<void(int)> set_exit);
void register_coexist(CLI::App& app, std::function<void(int)> set_exit);
void register_analyze(CLI::App& app, std::function<void(int)> set_exit);
void register_dsmc(CLI::App& app, std::function<void(int)> set_exit);
}  // namespace granmix::cli
