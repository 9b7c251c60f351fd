#pragma once
// The one resume store of the multi-point workflows (scan, coexistence scan): a
// directory with one file per point, so an interrupted run skips finished points.
// Point k is `point-<k, 5 digits>.json` = {"key": identity, "ok": bool, "payload": ...,
// "message": ...}, written atomically; `key` is everything the point's result depends
// on, so a directory of another run is refused, never mixed in.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace granmix {
class FileLock;
}

namespace granmix::workflows {

class PointStore {
 public:
  struct Entry {
    bool ok = false;
    std::string payload;  // JSON text (the workflow's own result)
    std::string message;  // why it failed
  };
  // Creates `directory`; with `lock`, holds <directory>/lock (InputError naming `what`
  // if another process holds it).
  PointStore(std::string directory, std::string what, bool lock);
  ~PointStore();
  PointStore(PointStore&&) noexcept;

  // The saved entry of point `index` if it finished with this `key_json`; nullopt if it
  // has no file or failed before (run it again). InputError if the file belongs to
  // another run (another key) or is not a point file.
  std::optional<Entry> finished(std::size_t index, const std::string& key_json) const;
  void save(std::size_t index, const std::string& key_json, const Entry& entry) const;
  std::string file(std::size_t index) const;
  const std::string& directory() const { return directory_; }

 private:
  std::string directory_, what_;
  std::unique_ptr<FileLock> lock_;
};

}  // namespace granmix::workflows
