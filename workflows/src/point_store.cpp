#include "granmix/workflows/point_store.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"

namespace granmix::workflows {

PointStore::PointStore(std::string directory, std::string what, bool lock)
    : directory_(std::move(directory)), what_(std::move(what)) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw FileError(directory_ + ": cannot create the work directory (" + ec.message() + ")");
  if (lock) lock_ = std::make_unique<FileLock>(directory_ + "/lock", what_);
}

PointStore::~PointStore() = default;
PointStore::PointStore(PointStore&&) noexcept = default;

std::string PointStore::file(std::size_t index) const { return fmt::format("{}/point-{:05d}.json", directory_, index); }

std::optional<PointStore::Entry> PointStore::finished(std::size_t index, const std::string& key_json) const {
  const std::string path = file(index);
  if (!std::filesystem::exists(path)) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(path, "point file"));
  } catch (const nlohmann::json::exception&) {
    // A torn file cannot exist (atomic writes): this one was made by something else.
    throw InputError(path + ": not a granmix point file; remove " + directory_ + " or choose another output");
  }
  // A point file of granmix 0.1 (before this store): its result is run again, not trusted.
  if (j.is_object() && j.contains("parameters") && j.contains("row") && !j.contains("key")) return std::nullopt;
  if (!j.is_object() || !j.contains("key") || !j.contains("ok"))
    throw InputError(path + ": not a granmix point file (or one of an older granmix); remove " + directory_ +
                     " or choose another output");
  if (j["key"] != nlohmann::json::parse(key_json))
    throw InputError(path + ": holds a point of a different scan (other parameters) than " + what_ + "; remove " +
                     directory_ + " or choose another output");
  if (!j["ok"].is_boolean() || !j["ok"].get<bool>()) return std::nullopt;  // failed before: run again
  Entry e;
  e.ok = true;
  e.payload = j.value("payload", nlohmann::json()).dump();
  return e;
}

void PointStore::save(std::size_t index, const std::string& key_json, const Entry& entry) const {
  const nlohmann::json j = {{"key", nlohmann::json::parse(key_json)},
                            {"ok", entry.ok},
                            {"payload", entry.payload.empty() ? nlohmann::json() : nlohmann::json::parse(entry.payload)},
                            {"message", entry.message}};
  write_file_atomically(file(index), j.dump(1) + "\n");
}

}  // namespace granmix::workflows
