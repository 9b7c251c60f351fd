#pragma once
// Pieces shared by the granmix subcommands: the model flags, provenance,
// output formats and the mapping of library errors to exit codes.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "granmix/core/files.hpp"
#include "granmix/core/statistics.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/mixture.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/workflows/records.hpp"

namespace granmix::cli {

// Exit codes of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     // unexpected error
inline constexpr int kExitBadInput = 2;    // a parameter or input file is invalid
inline constexpr int kExitNoSolution = 3;  // a solver or integrator did not converge
inline constexpr int kExitFileError = 4;   // a file could not be written or read (full disk, permissions)

// The mixture / collision / driving flags that every physics subcommand shares.
struct ModelFlags {
  double q = 0.476;
  double xs = 0.5;
  double alpha = 0.94;
  std::optional<double> alpha_ss, alpha_ls, alpha_ll;
  double Tb = 25.0;
  double gamma = 1.0;
  std::string driving = "langevin";  // langevin | white-noise | delta (Delta model + Langevin bath, gamma >= 0)
  double delta = 0.0;                // Delta of the Delta model (docs/kinetic-theory.md Eq. 40)
  std::optional<double> mass_ratio;
  std::optional<double> sigma_ls;
  bool additive = false;

  void add_to(CLI::App& app);
  // Takes the model a granmix chi table was made with (its provenance line,
  // read_chi_table_provenance): a flag left at its default takes the table's value;
  // a flag given with another value is an InputError naming both values, unless
  // `override_table` (--override-table-model). `table` names the file in messages.
  // Parameters in `free` (alpha, gamma, Tb: fitted) keep the flags' values as
  // starting guesses.
  void adopt_table_model(const nlohmann::json& parameters, const std::string& table, bool override_table,
                         const std::vector<std::string>& free = {});
  theory::Mixture mixture() const;          // throws ParameterError
  theory::Restitution restitution() const;  // throws ParameterError
  theory::Driving driving_model() const;    // throws ParameterError
  nlohmann::json to_json() const;
  // Whether the flag (without dashes, e.g. "Tb") was given on the command line.
  bool given(const std::string& flag) const;

 private:
  // The options as registered by add_to, to tell a given flag from a default.
  std::map<std::string, const CLI::Option*> options_;
};

// Where chi_ij(phi) comes from: exactly one of --chi, --chi-model, --chi-table.
struct ChiSourceFlags {
  std::string chi;
  std::string chi_model;
  std::string chi_table;
  std::string branch;
  bool override_table_model = false;
  void add_to(CLI::App& app);
  // Throws ParameterError / InputError. `description` receives the source's name.
  // Without --chi, --chi-model or --chi-table: the default model of the phase
  // (--branch, default fluid): lens for a non-additive fluid, jenkins-mancini for an
  // additive one, s1-cell for the S1 crystal (docs/kinetic-theory.md §4).
  std::unique_ptr<theory::ContactValueModel> make_model(std::string* description, const theory::Mixture& mixture,
                                                        const theory::Restitution& restitution) const;
  void record(nlohmann::json& parameters) const;
  // Without --branch, a chi table holding both branches (scan --branch auto) is read on the one
  // branch whose rows span every phi in `phis`; none or both is a ParameterError naming the ranges.
  void choose_table_branch(const std::vector<double>& phis);
};

// `granmix COMMAND: warning: chi model 'MODEL' at phi = A .. B (n points): CAVEAT` on stderr, one
// line per distinct caveat of (phi, caveat) pairs ("" = silent; MODEL "" = "the chi model").
void warn_chi_caveats(const std::string& command, const std::string& model,
                      const std::vector<std::pair<double, std::string>>& caveats);
// The same for one point of `model` (ContactValueModel::caveat); returns the caveat ("" when silent).
std::string warn_chi_caveat(const std::string& command, const theory::ContactValueModel& model,
                            const theory::Mixture& mixture, double phi);

// The note for S1 rows of a chi table left out because their crystal melted (read_chi_table).
void note_melted_rows(const std::string& table, const std::vector<double>& melted);

// Chi tables written by granmix (sample, scan) start with one line
// "# granmix-chi-table <version> <provenance JSON>" carrying the run's model
// (docs/fitting.md §1; workflows/chi_table.hpp reads and writes it).
using workflows::chi_table_preamble;
using workflows::kChiTableFormatVersion;
using workflows::read_chi_table_provenance;
// If `table` is a granmix chi table, model.adopt_table_model(its model). Returns whether it was.
bool adopt_chi_table_model(ModelFlags& model, const std::string& table, bool override_table,
                           const std::vector<std::string>& free = {});

// Expands `SUBCOMMAND ... --config FILE.toml ...` into the equivalent flags:
// each TOML key is a flag name of that subcommand (e.g. phi = 0.8 -> --phi 0.8,
// validate = true -> --validate). Flags on the command line win over the file.
// Throws InputError naming the file and the unknown key or bad value.
std::vector<std::string> expand_config_files(const CLI::App& app, const std::vector<std::string>& args);

#ifdef GRANMIX_HAVE_MPI
// Every rank's texts[k] for the indices k it owns (k % ranks == rank) collected on rank 0,
// which gets all of `texts` filled in; other ranks keep theirs. A text is one line (its
// newlines but a last one travel as spaces), so scan and coexist-scan exchange rows this way.
void gather_indexed_on_root(std::vector<std::string>& texts, int rank, int ranks);
#endif

// A CLI11 check for integer flags: a plain decimal integer (no sign but an optional
// '+', no leading zeros: "0500" is not 320 in octal, "-1" does not wrap) in [lo, hi].
CLI::Validator decimal_integer(unsigned long long lo, unsigned long long hi);
// A CLI11 check for floating-point flags: finite and not subnormal (no physical scale is
// 1e-310). main() puts it on every FLOAT option of every subcommand.
CLI::Validator finite_number();
// Adds `--print-config` to every subcommand that runs something: prints a TOML template of
// its flags (each with its help text and default; flags without a default commented out) that
// `--config FILE.toml` reads back.
void add_print_config(CLI::App& app);
// Adds finite_number() to every FLOAT option of `app` and of its subcommands, recursively.
void check_every_float_option(CLI::App& app);

// Parses "START:STOP:COUNT" (COUNT >= 1) into COUNT evenly spaced values.
std::vector<double> parse_range(const std::string& flag, const std::string& text);
// Parses "a,b,c" into exactly `count` numbers.
std::vector<double> parse_list(const std::string& flag, const std::string& text, size_t count);

// {"program","version","git_revision","command","parameters"}, plus "run_caps" when
// GRANMIX_MAX_N / GRANMIX_MAX_TIME are set.
nlohmann::json provenance(const std::string& command, const nlohmann::json& parameters);

// Smoke-test caps (README, "Environment variables"): GRANMIX_MAX_N and GRANMIX_MAX_TIME cap
// every simulation's particle number and each of its simulated times (--equilibrate, --time,
// --max-time), so the documented examples run in seconds in the tests. A value that a cap
// lowers is named on stderr; the provenance carries the caps. Throws ParameterError naming
// the variable when it is not a number in range.
void apply_run_caps(const std::string& command, std::size_t* N, std::initializer_list<std::pair<const char*, double*>> times);
using workflows::per_ordered_pair;  // workflows/records.hpp

// j.dump(indent), refusing a JSON with a non-finite number anywhere (nlohmann writes NaN
// as null): throws std::runtime_error naming the key, so no such file is ever written.
std::string checked_dump(const nlohmann::json& j, int indent = 2);

// One process per output directory: granmix::FileLock (core/files.hpp).
using DirectoryLock = granmix::FileLock;

// Writes text to stdout if `path` is empty, else granmix::write_file_atomically(path, text).
void write_output(const std::string& path, const std::string& text);

// `--format json|table` of a subcommand whose result is one JSON object (hcs, fit, coexist):
// adds the option (default json) and renders the result in the chosen form. The table is the
// JSON flattened to aligned `key/subkey  value` lines (arrays of up to 8 numbers inline, longer
// ones as their length), under a `# granmix VERSION COMMAND` line; provenance stays in the JSON.
void add_result_format(CLI::App& sub, std::string& format);
std::string render_result(const nlohmann::json& result, const std::string& format, const std::string& command);

// Runs a subcommand body, mapping library exceptions to messages and exit codes.
template <class F>
int run_guarded(const std::string& command, F&& body);
int report_error(const std::string& command, const std::exception& e, int code);
int handle_current_exception(const std::string& command);

template <class F>
int run_guarded(const std::string& command, F&& body) {
  try {
    return body();
  } catch (...) {
    return handle_current_exception(command);
  }
}

}  // namespace granmix::cli
