#include "common.hpp"

#include <fcntl.h>
#include <sys/file.h>
#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif
#include <fmt/format.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <iostream>
#include <limits>
#include <stdexcept>

#include "granmix/sim/model.hpp"
#include "granmix/core/csv.hpp"
#include "granmix/workflows/records.hpp"
#include "granmix/workflows/table_fits.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/version.hpp"

namespace granmix::cli {

void ModelFlags::add_to(CLI::App& app) {
  options_["q"] = app.add_option("--q", q, "size ratio sigma_S/sigma_L, (0, 1]")->capture_default_str();
  options_["xs"] = app.add_option("--xs", xs, "number fraction of small disks x_S, [0, 1]")->capture_default_str();
  options_["alpha"] = app.add_option("--alpha", alpha, "coefficient of normal restitution, (0, 1]")->capture_default_str();
  options_["alpha-ss"] = app.add_option("--alpha-ss", alpha_ss, "restitution of S-S collisions (default --alpha)");
  options_["alpha-ls"] = app.add_option("--alpha-ls", alpha_ls, "restitution of L-S collisions (default --alpha)");
  options_["alpha-ll"] = app.add_option("--alpha-ll", alpha_ll, "restitution of L-L collisions (default --alpha)");
  options_["Tb"] = app.add_option("--Tb", Tb, "bath temperature T_b in units of epsilon, (0, inf)")->capture_default_str();
  options_["gamma"] = app.add_option("--gamma", gamma, "bath friction rate gamma, [0, inf)")->capture_default_str();
  options_["driving"] = app.add_option("--driving", driving,
                                       "bath model: langevin | white-noise | delta (Delta model: every collision adds 2 Delta "
                                       "to the normal relative velocity, with the Langevin bath on top, gamma >= 0)")
                            ->capture_default_str();
  options_["delta"] = app.add_option("--delta", delta, "Delta of --driving delta, (0, 1e6]")->capture_default_str();
  options_["mass-ratio"] = app.add_option("--mass-ratio", mass_ratio, "m_S/m_L (default q^2: equal areal mass density)");
  auto* sls = app.add_option("--sigma-ls", sigma_ls,
                             "S-L contact distance in units of sigma_L (default sqrt(q)), [q, 1]");
  options_["sigma-ls"] = sls;
  options_["additive"] = app.add_flag("--additive", additive, "additive S-L contact distance (sigma_S+sigma_L)/2")->excludes(sls);
}

bool ModelFlags::given(const std::string& flag) const {
  const auto it = options_.find(flag);
  return it != options_.end() && it->second->count() > 0;
}

void ModelFlags::adopt_table_model(const nlohmann::json& p, const std::string& table, bool override_table,
                                   const std::vector<std::string>& free) {
  auto is_free = [&](const std::string& name) { return std::find(free.begin(), free.end(), name) != free.end(); };
  auto number = [&](const char* key) {
    if (!p.contains(key) || !p[key].is_number())
      throw InputError(table + ": the table's model line lacks '" + key + "'");
    return p[key].get<double>();
  };
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); };
  auto conflict = [&](const std::string& flag, const std::string& mine, const std::string& theirs) {
    throw InputError("--" + flag + " = " + mine + " contradicts the chi table " + table + ", made with " + flag +
                     " = " + theirs + " (drop the flag to use the table's model, or pass --override-table-model)");
  };
  // Each model quantity: adopt it unless a flag gives it; a given flag must agree.
  auto scalar = [&](const char* flag, const char* key, double& field) {
    const double theirs = number(key);
    if (!given(flag)) field = theirs;
    else if (!same(field, theirs) && !override_table) conflict(flag, format_number(field), format_number(theirs));
  };
  scalar("q", "q", q);
  scalar("xs", "xs", xs);
  if (!is_free("Tb")) scalar("Tb", "Tb", Tb);
  if (!is_free("gamma")) scalar("gamma", "gamma", gamma);
  if (p.contains("delta") && p["delta"].is_number()) scalar("delta", "delta", delta);
  if (p.contains("driving") && p["driving"].is_string()) {
    const std::string theirs = p["driving"].get<std::string>();
    if (!given("driving")) driving = theirs;
    else if (driving != theirs && !override_table) conflict("driving", driving, theirs);
  }
  // Restitution: the pair values the user's flags give, against the table's.
  const theory::Restitution mine_r{alpha_ss.value_or(alpha), alpha_ls.value_or(alpha), alpha_ll.value_or(alpha)};
  const double theirs_r[3] = {number("alpha_SS"), number("alpha_LS"), number("alpha_LL")};
  const char* alpha_flags[3] = {"alpha-ss", "alpha-ls", "alpha-ll"};
  std::optional<double>* alpha_fields[3] = {&alpha_ss, &alpha_ls, &alpha_ll};
  const double mine_alpha[3] = {mine_r.SS, mine_r.LS, mine_r.LL};
  for (int k = 0; k < 3 && !is_free("alpha"); ++k) {
    const bool flag_given = given(alpha_flags[k]) || given("alpha");
    if (!flag_given) *alpha_fields[k] = theirs_r[k];
    else if (!same(mine_alpha[k], theirs_r[k]) && !override_table)
      conflict(given(alpha_flags[k]) ? alpha_flags[k] : "alpha", format_number(mine_alpha[k]),
               format_number(theirs_r[k]) + " (" + std::string(alpha_flags[k]) + ")");
  }
  // Masses and the S-L contact distance: compare the values they produce.
  const double theirs_mass = number("mass_ratio");
  if (!given("mass-ratio")) mass_ratio = theirs_mass;
  else if (!same(*mass_ratio, theirs_mass) && !override_table)
    conflict("mass-ratio", format_number(*mass_ratio), format_number(theirs_mass));
  const double theirs_sigma = number("sigma_LS");
  const std::string theirs_rule = p.value("contact_rule", std::string());
  if (!given("sigma-ls") && !given("additive")) {
    additive = theirs_rule == "additive";
    if (!additive && theirs_rule != "geometric") sigma_ls = theirs_sigma;
    else sigma_ls.reset();
  } else {
    const double mine_sigma = additive ? (1.0 + q) / 2.0 : *sigma_ls;
    if (!same(mine_sigma, theirs_sigma) && !override_table)
      conflict(additive ? "additive" : "sigma-ls", format_number(mine_sigma), format_number(theirs_sigma));
  }
}

theory::Mixture ModelFlags::mixture() const {
  theory::Mixture m;
  m.size_ratio = q;
  m.small_fraction = xs;
  m.mass_ratio = mass_ratio;
  if (additive) {
    m.contact_rule = theory::ContactRule::additive;
  } else if (sigma_ls) {
    m.contact_rule = theory::ContactRule::explicit_value;
    m.explicit_sigma_LS = *sigma_ls;
  }
  m.validate();
  return m;
}

theory::Restitution ModelFlags::restitution() const {
  theory::Restitution r{alpha_ss.value_or(alpha), alpha_ls.value_or(alpha), alpha_ll.value_or(alpha)};
  // Report the flag the user actually typed.
  const std::pair<const char*, double> checks[] = {
      {alpha_ss ? "alpha-ss" : "alpha", r.SS}, {alpha_ls ? "alpha-ls" : "alpha", r.LS}, {alpha_ll ? "alpha-ll" : "alpha", r.LL}};
  for (auto [name, value] : checks)
    if (!std::isfinite(value) || !(value > 0.0 && value <= 1.0)) throw ParameterError(name, value, "(0, 1]");
  return r;
}

theory::Driving ModelFlags::driving_model() const {
  theory::Driving d;
  if (driving == "langevin" || driving == "delta") d.model = theory::DrivingModel::langevin;
  else if (driving == "white-noise") d.model = theory::DrivingModel::white_noise;
  else throw ParameterError("driving", driving, "{langevin, white-noise, delta}");
  if (driving == "delta") {
    if (!std::isfinite(delta) || !(delta > 0.0 && delta <= 1e6)) throw ParameterError("delta", delta, "(0, 1e6] with --driving delta");
    d.delta = delta;
  } else if (delta != 0.0) {
    throw ParameterError("delta", delta, "(only with --driving delta)");
  }
  d.gamma = gamma;
  d.bath_temperature = Tb;
  d.validate();
  return d;
}

nlohmann::json ModelFlags::to_json() const { return workflows::model_record(mixture(), restitution(), driving_model()); }

void ChiSourceFlags::add_to(CLI::App& app) {
  app.add_option("--chi", chi, "constant contact values chi_SS,chi_LS,chi_LL (each >= 0)");
  app.add_option("--chi-model", chi_model,
                 "lens | jenkins-mancini | henderson | s1-cell (default: lens for a non-additive fluid, "
                 "jenkins-mancini for an additive one, s1-cell with --branch s1)");
  app.add_option("--chi-table", chi_table, "CSV with columns phi,chi_SS,chi_LS,chi_LL (interpolated in phi)");
  app.add_option("--branch", branch, "fluid | s1: the phase (its default chi model, or the chi table's rows)");
  app.add_flag("--override-table-model", override_table_model,
               "let model flags differ from the model a granmix chi table was made with");
}

void warn_chi_caveats(const std::string& command, const std::string& model,
                      const std::vector<std::pair<double, std::string>>& caveats) {
  for (const auto& m : workflows::chi_caveat_warnings(model, caveats)) std::cerr << "granmix " << command << ": " << m << '\n';
}

std::string warn_chi_caveat(const std::string& command, const theory::ContactValueModel& model,
                            const theory::Mixture& mixture, double phi) {
  std::string c = model.caveat(mixture, phi);
  warn_chi_caveats(command, model.name(), {{phi, c}});
  return c;
}

void note_melted_rows(const std::string& table, const std::vector<double>& melted) {
  if (!melted.empty())
    std::cerr << "granmix: note: " << table << ": " << theory::melted_s1_note(melted)
              << ": left out of the s1 contact values\n";
}

std::unique_ptr<theory::ContactValueModel> ChiSourceFlags::make_model(std::string* description,
                                                                      const theory::Mixture& mixture,
                                                                      const theory::Restitution& restitution) const {
  const int sources = !chi.empty() + !chi_model.empty() + !chi_table.empty();
  if (sources > 1) throw ParameterError("chi", "several sources", "exactly one of --chi, --chi-model, --chi-table");
  if (!branch.empty() && !chi.empty()) throw ParameterError("branch", branch, "(not with --chi: constant values have no branch)");
  if (!chi.empty()) {
    const auto v = parse_list("chi", chi, 3);
    for (double x : v)
      if (!(x >= 0.0)) throw ParameterError("chi", chi, "three values chi_SS,chi_LS,chi_LL each in [0, inf)");
    *description = "constant";
    return theory::make_constant_chi({v[0], v[1], v[2]});
  }
  if (!chi_table.empty()) {
    *description = "table";
    std::vector<double> melted;
    auto rows = theory::read_chi_table(chi_table, branch, &melted);
    note_melted_rows(chi_table, melted);
    return theory::make_table_chi(std::move(rows), chi_table);
  }
  if (!chi_model.empty()) {
    auto model = theory::make_chi_model(chi_model, restitution);
    *description = model->name();
    return model;
  }
  auto model = theory::make_default_chi(theory::parse_phase(branch.empty() ? "fluid" : branch), mixture, restitution);
  *description = model->name();
  return model;
}

void ChiSourceFlags::choose_table_branch(const std::vector<double>& phis) {
  if (!chi_table.empty() && branch.empty() && !phis.empty()) branch = theory::chi_table_branch_for(chi_table, phis);
}

void ChiSourceFlags::record(nlohmann::json& parameters) const {
  if (!chi.empty()) parameters["chi"] = chi;
  if (!chi_model.empty()) parameters["chi_model"] = chi_model;
  if (!chi_table.empty()) parameters["chi_table"] = chi_table;
  if (!branch.empty()) parameters["branch"] = branch;
}

bool adopt_chi_table_model(ModelFlags& model, const std::string& table, bool override_table,
                           const std::vector<std::string>& free) {
  if (table.empty()) return false;
  const auto parameters = read_chi_table_provenance(table);
  if (!parameters) return false;
  model.adopt_table_model(*parameters, table, override_table, free);
  return true;
}

namespace {
std::string toml_template(const CLI::App& sub) {
  std::string out = "# granmix " + sub.get_name() + ": every flag, its default (granmix " + granmix::version() +
                    "). Use with --config FILE.toml; flags on the command line win.\n";
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->get_lnames().empty()) continue;
    const std::string name = opt->get_lnames().front();
    if (name == "help" || name == "config" || name == "print-config") continue;
    out += "\n# " + opt->get_description() + "\n";
    if (opt->get_expected_min() == 0) {
      out += name + " = false\n";
      continue;
    }
    const std::string value = opt->get_default_str();
    const std::string type = opt->get_type_name();
    const bool numeric = type.find("FLOAT") != std::string::npos || type.find("INT") != std::string::npos;
    if (value.empty()) out += "# " + name + " =\n";
    else if (numeric) out += name + " = " + value + "\n";
    else out += name + " = \"" + value + "\"\n";
  }
  return out;
}
}  // namespace

void add_print_config(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (!sub->get_subcommands([](const CLI::App*) { return true; }).empty()) {
      add_print_config(*sub);  // `fit`: its subcommands run, not it
      continue;
    }
    // expand_config_files reads --config before parsing: registered here so --help lists it everywhere.
    if (!sub->get_option_no_throw("--config"))
      sub->add_option("--config", "TOML file whose keys are these flags without dashes; flags win");
    sub->add_flag_callback("--print-config", [sub] {
      std::cout << toml_template(*sub);
      std::exit(0);
    }, "print a TOML template of these flags (for --config) and exit");
  }
}

std::vector<std::string> expand_config_files(const CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> out;
  const CLI::App* sub = nullptr;
  std::vector<std::string> rest;
  size_t config_at = args.size();
  for (size_t k = 0; k < args.size(); ++k) {
    // The subcommand the flags belong to: `fit` -> `fit chi` (nested subcommands).
    const CLI::App* parent = sub ? sub : &app;
    const CLI::App* named = nullptr;
    if (rest.empty() && config_at == args.size())
      for (const CLI::App* s : parent->get_subcommands([](const CLI::App*) { return true; }))
        if (s->get_name() == args[k]) named = s;
    if (named || !sub) {
      out.push_back(args[k]);
      if (named) sub = named;
      continue;
    }
    if ((args[k] == "--config") && k + 1 < args.size() && config_at == args.size()) {
      config_at = k;
      ++k;
      continue;
    }
    if (args[k].rfind("--config=", 0) == 0 && config_at == args.size()) {
      config_at = k;
      continue;
    }
    rest.push_back(args[k]);
  }
  if (!sub || config_at == args.size()) return args;
  const std::string path = args[config_at] == "--config" ? args[config_at + 1] : args[config_at].substr(9);
  toml::table table;
  try {
    table = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ": " << e.description();
    throw InputError(m.str());
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot read the TOML file (" + e.what() + ")");
  }
  auto given = [&](const std::string& flag) {
    for (const auto& a : rest)
      if (a == flag || a.rfind(flag + "=", 0) == 0) return true;
    return false;
  };
  for (const auto& [key, node] : table) {
    const std::string flag = "--" + std::string(key.str());
    const CLI::Option* opt = sub->get_option_no_throw(flag);
    if (!opt || flag == "--config")
      throw InputError(path + ": unknown key '" + std::string(key.str()) + "' (keys are the flags of granmix " +
                       sub->get_name() + ", without the dashes)");
    if (given(flag)) continue;
    if (node.is_boolean()) {
      if (opt->get_expected_min() != 0)
        throw InputError(path + ": key '" + std::string(key.str()) + "' takes a value, not true/false");
      if (**node.as_boolean()) out.push_back(flag);
    } else if (node.is_string()) {
      out.push_back(flag);
      out.push_back(**node.as_string());
    } else if (node.is_integer()) {
      out.push_back(flag);
      out.push_back(std::to_string(**node.as_integer()));
    } else if (node.is_floating_point()) {
      out.push_back(flag);
      out.push_back(format_number(**node.as_floating_point()));
    } else {
      throw InputError(path + ": key '" + std::string(key.str()) + "' must be a number, string or boolean");
    }
  }
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

#ifdef GRANMIX_HAVE_MPI
void gather_indexed_on_root(std::vector<std::string>& texts, int rank, int ranks) {
  std::string mine;  // "index\ttext\n" records
  for (std::size_t k = static_cast<std::size_t>(rank); k < texts.size(); k += static_cast<std::size_t>(ranks)) {
    std::string text = texts[k];
    if (!text.empty() && text.back() == '\n') text.pop_back();
    std::replace(text.begin(), text.end(), '\n', ' ');
    mine += std::to_string(k) + '\t' + text + '\n';
  }
  int length = static_cast<int>(mine.size());
  std::vector<int> lengths(ranks), offsets(ranks);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank == 0) {
    int total = 0;
    for (int r = 0; r < ranks; ++r) offsets[r] = total, total += lengths[r];
    all.resize(total);
  }
  MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (rank != 0) return;
  std::istringstream in(all);
  for (std::string line; std::getline(in, line);) {
    const auto tab = line.find('\t');
    texts.at(std::stoul(line.substr(0, tab))) = line.substr(tab + 1) + '\n';
  }
}
#endif

CLI::Validator decimal_integer(unsigned long long lo, unsigned long long hi) {
  const std::string range = "a decimal integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::string digits = text;
        if (!digits.empty() && digits[0] == '+') digits.erase(0, 1);
        const bool plain = !digits.empty() && digits.size() <= 20 &&
                           std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
                           (digits.size() == 1 || digits[0] != '0');
        errno = 0;
        const unsigned long long value = plain ? std::strtoull(digits.c_str(), nullptr, 10) : 0;
        if (!plain || errno == ERANGE || value < lo || value > hi)
          return "= " + text + " is outside the allowed range " + range;
        text = digits;
        return "";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str()) return "";  // not a number at all: CLI11's own conversion reports it
        if (!std::isfinite(v) || (v != 0.0 && std::abs(v) < std::numeric_limits<double>::min()))
          return "= " + text + " is outside the allowed range (finite numbers, not subnormal)";
        return "";
      },
      "");
}

void check_every_float_option(CLI::App& app) {
  for (CLI::Option* opt : app.get_options())
    if (opt->get_type_name() == "FLOAT") opt->check(finite_number());
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) check_every_float_option(*sub);
}

std::vector<double> parse_range(const std::string& flag, const std::string& text) {
  const std::string allowed = "START:STOP:COUNT with finite START, STOP and an integer COUNT >= 1";
  const auto a = text.find(':');
  const auto b = a == std::string::npos ? a : text.find(':', a + 1);
  if (b == std::string::npos || text.find(':', b + 1) != std::string::npos) throw ParameterError(flag, text, allowed);
  double start = 0, stop = 0;
  long count = 0;
  try {
    size_t used = 0;
    start = std::stod(text.substr(0, a), &used);
    if (used != a) throw std::invalid_argument("trailing");
    const std::string s2 = text.substr(a + 1, b - a - 1);
    stop = std::stod(s2, &used);
    if (used != s2.size()) throw std::invalid_argument("trailing");
    const std::string s3 = text.substr(b + 1);
    count = std::stol(s3, &used);
    if (used != s3.size()) throw std::invalid_argument("trailing");
  } catch (const std::logic_error&) {
    throw ParameterError(flag, text, allowed);
  }
  if (!std::isfinite(start) || !std::isfinite(stop) || count < 1 || count > 10000000)
    throw ParameterError(flag, text, allowed + " (COUNT <= 1e7)");
  std::vector<double> values(static_cast<size_t>(count));
  for (long k = 0; k < count; ++k)
    values[k] = count == 1 ? start : start + (stop - start) * static_cast<double>(k) / static_cast<double>(count - 1);
  return values;
}

std::vector<double> parse_list(const std::string& flag, const std::string& text, size_t count) {
  std::vector<double> values;
  std::string item;
  std::istringstream in(text);
  const std::string allowed = std::to_string(count) + " comma-separated finite numbers";
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(values.back())) throw std::invalid_argument("bad");
    } catch (const std::logic_error&) {
      throw ParameterError(flag, text, allowed);
    }
  }
  if (values.size() != count) throw ParameterError(flag, text, allowed);
  return values;
}

namespace {
// The value of a cap variable, nullopt when unset or empty.
std::optional<double> run_cap(const char* variable, double low, double high) {
  const char* text = std::getenv(variable);
  if (!text || !*text) return std::nullopt;
  const auto value = parse_number(text);
  if (!value || !(*value >= low && *value <= high))
    throw ParameterError(variable, text, "[" + format_number(low) + ", " + format_number(high) + "] (a smoke-test cap; unset it for real runs)");
  return value;
}
}  // namespace

namespace {
bool g_caps_applied = false;  // provenance records run_caps only for a run the caps applied to
}  // namespace

void apply_run_caps(const std::string& command, std::size_t* N,
                    std::initializer_list<std::pair<const char*, double*>> times) {
  for (const char* variable : {"GRANMIX_MAX_N", "GRANMIX_MAX_TIME"})
    if (const char* text = std::getenv(variable); text && *text) g_caps_applied = true;
  if (const auto max_N = run_cap("GRANMIX_MAX_N", 2, 1e8); max_N && N && static_cast<double>(*N) > *max_N) {
    std::cerr << "granmix " << command << ": GRANMIX_MAX_N caps --N " << *N << " to " << *max_N << "\n";
    *N = static_cast<std::size_t>(*max_N);
  }
  if (const auto max_time = run_cap("GRANMIX_MAX_TIME", 1e-3, 1e12))
    for (const auto& [flag, value] : times)
      if (*value > *max_time) {
        std::cerr << "granmix " << command << ": GRANMIX_MAX_TIME caps " << flag << " " << *value << " to "
                  << *max_time << "\n";
        *value = *max_time;
      }
}

nlohmann::json provenance(const std::string& command, const nlohmann::json& parameters) {
  nlohmann::json p = workflows::provenance_record(command, parameters);
  if (g_caps_applied)
    for (const char* variable : {"GRANMIX_MAX_N", "GRANMIX_MAX_TIME"})
      if (const char* text = std::getenv(variable); text && *text) p["run_caps"][variable] = text;
  return p;
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty()) {
    std::cout << text << std::flush;
    if (!std::cout) throw FileError("stdout: write failed");
    return;
  }
  write_file_atomically(path, text);
}

std::string checked_dump(const nlohmann::json& j, int indent) { return workflows::checked_json(j, indent); }

void add_result_format(CLI::App& sub, std::string& format) {
  sub.add_option("--format", format, "json | csv (one header line, one row) | table")->capture_default_str();
}

namespace {
// The leaves of a result under their flattened keys (key/subkey, arrays of objects by index,
// provenance left out): a scalar, or an array of numbers kept whole. The table and the CSV
// render the same leaves.
void flatten(const nlohmann::json& j, const std::string& prefix,
             std::vector<std::pair<std::string, const nlohmann::json*>>& leaves) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!(prefix.empty() && it.key() == "provenance")) flatten(it.value(), prefix.empty() ? it.key() : prefix + "/" + it.key(), leaves);
  } else if (j.is_array() && !std::all_of(j.begin(), j.end(), [](const nlohmann::json& v) { return v.is_number(); })) {
    for (std::size_t k = 0; k < j.size(); ++k) flatten(j[k], prefix + "/" + std::to_string(k), leaves);
  } else {
    leaves.emplace_back(prefix, &j);
  }
}

// Arrays of up to this many numbers are shown (inline in the table, a column each in the CSV).
constexpr std::size_t kShownArray = 8;

// One CSV field (RFC 4180): quoted when it holds a comma, a quote or a line end.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// The CSV form: the leaves' keys as one header line, their values as one row (numbers as the
// JSON writes them: shortest round trip), so the results of many runs concatenate into one table.
// A short numeric array is a column per element (key/0, key/1, ...); a long one is named in a
// comment line.
std::string render_csv(const nlohmann::json& result) {
  std::vector<std::pair<std::string, const nlohmann::json*>> leaves;
  flatten(result, "", leaves);
  std::string header, values, omitted;
  auto column = [&](const std::string& key, const nlohmann::json& v) {
    header += (header.empty() ? "" : ",") + csv_field(key);
    values += (values.empty() ? "" : ",") + csv_field(v.is_string() ? v.get<std::string>() : v.dump());
  };
  for (const auto& [key, leaf] : leaves) {
    if (!leaf->is_array()) column(key, *leaf);
    else if (leaf->size() > kShownArray) omitted += (omitted.empty() ? "" : ", ") + key + " (" + std::to_string(leaf->size()) + " values)";
    else
      for (std::size_t k = 0; k < leaf->size(); ++k) column(key + "/" + std::to_string(k), (*leaf)[k]);
  }
  std::string out;
  if (result.contains("provenance")) out += "# " + result["provenance"].dump() + "\n";
  if (!omitted.empty()) out += "# not in this CSV (use --format json): " + omitted + "\n";
  return out + header + "\n" + values + "\n";
}

// The table form of one leaf: 10 significant digits, a short array inline.
std::string table_value(const nlohmann::json& leaf) {
  auto scalar = [](const nlohmann::json& v) {
    if (v.is_number_float()) return fmt::format("{:.10g}", v.get<double>());
    if (v.is_string()) return v.get<std::string>();
    return v.dump();
  };
  if (!leaf.is_array()) return scalar(leaf);
  if (leaf.size() > kShownArray) return fmt::format("[{} values: use --format json]", leaf.size());
  std::string line;
  for (const auto& v : leaf) line += (line.empty() ? "" : " ") + scalar(v);
  return line;
}
}  // namespace

std::string render_result(const nlohmann::json& result, const std::string& format, const std::string& command) {
  if (format == "json") return checked_dump(result, 2) + "\n";
  if (format != "table" && format != "csv") throw ParameterError("format", format, "{json, csv, table}");
  checked_dump(result, -1);  // the same refusal of non-finite numbers as the JSON
  if (format == "csv") return render_csv(result);
  std::vector<std::pair<std::string, const nlohmann::json*>> leaves;
  flatten(result, "", leaves);
  std::vector<std::pair<std::string, std::string>> rows;
  for (const auto& [key, leaf] : leaves) rows.emplace_back(key, table_value(*leaf));
  std::size_t width = 0;
  for (const auto& r : rows) width = std::max(width, r.first.size());
  std::string out = fmt::format("# granmix {} {}\n", granmix::version(), command);
  for (const auto& r : rows) out += fmt::format("{:<{}}  {}\n", r.first, width, r.second);
  return out;
}

int report_error(const std::string& command, const std::exception& e, int code) {
  std::cerr << "granmix " << command << ": error: " << e.what() << '\n';
  return code;
}

int handle_current_exception(const std::string& command) {
  try {
    throw;
  } catch (const ParameterError& e) {
    // A flag gets its dashes; an environment variable (GRANMIX_MAX_N, ...) is named as it is set.
    const bool variable = e.parameter().rfind("GRANMIX_", 0) == 0;
    std::cerr << "granmix " << command << ": error: " << (variable ? "" : "--") << e.what() << '\n';
    return kExitBadInput;
  } catch (const InputError& e) {
    return report_error(command, e, kExitBadInput);
  } catch (const NoSolution& e) {  // sim::SimulationError too
    return report_error(command, e, kExitNoSolution);
  } catch (const FileError& e) {  // names the file and the errno text
    return report_error(command, e, kExitFileError);
  } catch (const std::exception& e) {
    return report_error(command, e, kExitFailure);
  }
}

}  // namespace granmix::cli
