// granmix: command-line front end. Subcommands live in *_command.cpp files.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/version.hpp"

int main(int argc, char** argv) {
#ifdef GRANMIX_HAVE_MPI
  // Under mpirun (OpenMPI sets OMPI_COMM_WORLD_SIZE) the scan splits its grid over ranks.
  const bool under_mpi = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE");
  if (under_mpi) MPI_Init(&argc, &argv);
  struct Finalize {
    bool on;
    ~Finalize() {
      if (on) MPI_Finalize();
    }
  } finalize{under_mpi};
#endif
  CLI::App app{"granmix: kinetic theory of driven binary granular mixtures"};
  app.set_version_flag("--version", std::string("granmix ") + granmix::version() + " (" + granmix::git_revision() + ")");
  app.require_subcommand(1);
  // For scripts and tests: does this build split `scan` over MPI ranks?
  app.add_flag_callback("--mpi-support", [] {
#ifdef GRANMIX_HAVE_MPI
    std::cout << "yes\n";
#else
    std::cout << "no\n";
#endif
    std::exit(0);
  }, "print whether this build supports MPI scans, then exit");
  int exit_code = granmix::cli::kExitOk;
  auto set_exit = [&exit_code](int code) { exit_code = code; };
  granmix::cli::register_predict(app, set_exit);
  granmix::cli::register_cooling(app, set_exit);
  granmix::cli::register_sample(app, set_exit);
  granmix::cli::register_scan(app, set_exit);
  granmix::cli::register_fit(app, set_exit);
  granmix::cli::register_coexist(app, set_exit);
  granmix::cli::register_analyze(app, set_exit);
  granmix::cli::register_dsmc(app, set_exit);
  granmix::cli::check_every_float_option(app);
  granmix::cli::add_print_config(app);
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    args = granmix::cli::expand_config_files(app, args);
  } catch (const std::exception& e) {
    std::cerr << "granmix: error: " << e.what() << '\n';
    return granmix::cli::kExitBadInput;
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  try {
    app.parse(args);
  } catch (const CLI::ValidationError& e) {
    // decimal_integer's message, in the house form: "--N = 0500 is outside the allowed range ...".
    std::string message = e.what();
    const auto at = message.find(": = ");
    if (at != std::string::npos) message.replace(at, 4, " = ");
    std::cerr << "granmix: error: " << message << '\n';
    return granmix::cli::kExitBadInput;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : granmix::cli::kExitBadInput;
  }
  return exit_code;
}
