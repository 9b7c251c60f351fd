// granmix: command-line front end. Subcommands live in *_command.cpp files.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/theory/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"granmix: kinetic theory of driven binary granular mixtures"};
  app.set_version_flag("--version", std::string("granmix ") + granmix::version() + " (" + granmix::git_revision() + ")");
  app.require_subcommand(1);
  int exit_code = granmix::cli::kExitOk;
  auto set_exit = [&exit_code](int code) { exit_code = code; };
  granmix::cli::register_predict(app, set_exit);
  granmix::cli::register_cooling(app, set_exit);
  granmix::cli::register_sample(app, set_exit);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : granmix::cli::kExitBadInput;
  }
  return exit_code;
}
