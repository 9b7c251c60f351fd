#include "common.hpp"

#include <fcntl.h>
#ifdef GRANMIX_HAVE_MPI
#include <mpi.h>
#endif
#include <toml++/toml.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "granmix/sim/model.hpp"
#include "granmix/theory/errors.hpp"
#include "granmix/theory/version.hpp"

namespace granmix::cli {

void ModelFlags::add_to(CLI::App& app) {
  app.add_option("--q", q, "size ratio sigma_S/sigma_L, (0, 1]")->capture_default_str();
  app.add_option("--xs", xs, "number fraction of small disks x_S, [0, 1]")->capture_default_str();
  app.add_option("--alpha", alpha, "coefficient of normal restitution, (0, 1]")->capture_default_str();
  app.add_option("--alpha-ss", alpha_ss, "restitution of S-S collisions (default --alpha)");
  app.add_option("--alpha-ls", alpha_ls, "restitution of L-S collisions (default --alpha)");
  app.add_option("--alpha-ll", alpha_ll, "restitution of L-L collisions (default --alpha)");
  app.add_option("--Tb", Tb, "bath temperature T_b in units of epsilon, (0, inf)")->capture_default_str();
  app.add_option("--gamma", gamma, "bath friction rate gamma, [0, inf)")->capture_default_str();
  app.add_option("--driving", driving, "bath model: langevin | white-noise")->capture_default_str();
  app.add_option("--mass-ratio", mass_ratio, "m_S/m_L (default q^2: equal areal mass density)");
  auto* sls = app.add_option("--sigma-ls", sigma_ls,
                             "S-L contact distance in units of sigma_L (default sqrt(q)), [q, 1]");
  app.add_flag("--additive", additive, "additive S-L contact distance (sigma_S+sigma_L)/2")->excludes(sls);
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
  if (driving == "langevin") d.model = theory::DrivingModel::langevin;
  else if (driving == "white-noise") d.model = theory::DrivingModel::white_noise;
  else throw ParameterError("driving", driving, "{langevin, white-noise}");
  d.gamma = gamma;
  d.bath_temperature = Tb;
  d.validate();
  return d;
}

nlohmann::json ModelFlags::to_json() const {
  const theory::Mixture m = mixture();
  const theory::Restitution r = restitution();
  return {{"q", q},
          {"xs", xs},
          {"alpha_SS", r.SS},
          {"alpha_LS", r.LS},
          {"alpha_LL", r.LL},
          {"Tb", Tb},
          {"gamma", gamma},
          {"driving", driving},
          {"mass_ratio", m.mass(theory::kSmall) / m.mass(theory::kLarge)},
          {"sigma_LS", m.contact_distance(theory::kSmall, theory::kLarge)},
          {"contact_rule", theory::to_string(m.contact_rule)}};
}

void ChiSourceFlags::add_to(CLI::App& app) {
  app.add_option("--chi", chi, "constant contact values chi_SS,chi_LS,chi_LL (each >= 0)");
  app.add_option("--chi-model", chi_model, "henderson | jenkins-mancini (default jenkins-mancini)");
  app.add_option("--chi-table", chi_table, "CSV with columns phi,chi_SS,chi_LS,chi_LL (interpolated in phi)");
  app.add_option("--branch", branch, "branch of the chi table to use (fluid | s1 | ...)");
}

std::unique_ptr<theory::ContactValueModel> ChiSourceFlags::make_model(std::string* description) const {
  const int sources = !chi.empty() + !chi_model.empty() + !chi_table.empty();
  if (sources > 1) throw ParameterError("chi", "several sources", "exactly one of --chi, --chi-model, --chi-table");
  if (!branch.empty() && chi_table.empty()) throw ParameterError("branch", branch, "(only with --chi-table)");
  if (!chi.empty()) {
    const auto v = parse_list("chi", chi, 3);
    for (double x : v)
      if (!(x >= 0.0)) throw ParameterError("chi", chi, "three values chi_SS,chi_LS,chi_LL each in [0, inf)");
    *description = "constant";
    return theory::make_constant_chi({v[0], v[1], v[2]});
  }
  if (!chi_table.empty()) {
    *description = "table";
    return theory::make_table_chi(theory::read_chi_table(chi_table, branch), chi_table);
  }
  auto model = theory::make_chi_model(chi_model.empty() ? "jenkins-mancini" : chi_model);
  *description = model->name();
  return model;
}

void ChiSourceFlags::record(nlohmann::json& parameters) const {
  if (!chi.empty()) parameters["chi"] = chi;
  if (!chi_model.empty()) parameters["chi_model"] = chi_model;
  if (!chi_table.empty()) parameters["chi_table"] = chi_table;
  if (!branch.empty()) parameters["branch"] = branch;
}

std::vector<std::string> expand_config_files(const CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> out;
  const CLI::App* sub = nullptr;
  std::vector<std::string> rest;
  size_t config_at = args.size();
  for (size_t k = 0; k < args.size(); ++k) {
    if (!sub) {
      out.push_back(args[k]);
      for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
        if (s->get_name() == args[k]) sub = s;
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
std::string gather_text_on_root(const std::string& mine) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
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
  return all;
}
#endif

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

nlohmann::json provenance(const std::string& command, const nlohmann::json& parameters) {
  return {{"program", "granmix"},
          {"version", granmix::version()},
          {"git_revision", granmix::git_revision()},
          {"command", command},
          {"parameters", parameters}};
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty()) {
    std::cout << text << std::flush;
    return;
  }
  const std::filesystem::path target(path);
  const std::filesystem::path temp = target.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n <= 0) {
      ::close(fd);
      std::filesystem::remove(temp);
      throw InputError(path + ": write failed");
    }
    written += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  std::filesystem::rename(temp, target);
}

int report_error(const std::string& command, const std::exception& e, int code) {
  std::cerr << "granmix " << command << ": error: " << e.what() << '\n';
  return code;
}

int handle_current_exception(const std::string& command) {
  try {
    throw;
  } catch (const ParameterError& e) {
    std::cerr << "granmix " << command << ": error: --" << e.what() << '\n';
    return kExitBadInput;
  } catch (const sim::InvalidParameter& e) {
    std::cerr << "granmix " << command << ": error: --" << e.what() << '\n';
    return kExitBadInput;
  } catch (const sim::SimulationError& e) {
    return report_error(command, e, kExitNoSolution);
  } catch (const InputError& e) {
    return report_error(command, e, kExitBadInput);
  } catch (const std::domain_error& e) {
    return report_error(command, e, kExitNoSolution);
  } catch (const std::exception& e) {
    return report_error(command, e, kExitFailure);
  }
}

}  // namespace granmix::cli
