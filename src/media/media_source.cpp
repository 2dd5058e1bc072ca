#include "media/media_source.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>

#include "core/log.hpp"

namespace talkhead {
namespace {

std::atomic<double>& default_max() {
  static std::atomic<double> seconds{kDefaultMaxMediaSeconds};
  return seconds;
}

// A warning is logged once however many sources and readers give it (training reads a
// sentence's media for its features, its frame count and its video fits). The lines kept to
// know are bounded: a long-running process (a service) forgets them by the thousand, and may
// then log one again.
bool first_time_logged(const std::string& line) {
  constexpr std::size_t kKept = 4096;
  static std::mutex mutex;
  static std::set<std::string> logged;
  std::lock_guard lock(mutex);
  if (logged.size() >= kKept) logged.clear();
  return logged.insert(line).second;
}

}  // namespace

void set_default_max_media_seconds(double seconds) {
  if (!(seconds > 0)) throw std::invalid_argument("set_default_max_media_seconds: seconds must be positive");
  default_max() = seconds;
}

double default_max_media_seconds() { return default_max(); }

struct MediaSource::Shared {
  std::filesystem::path path;
  std::string bytes;
  std::string name;
  bool in_memory = false;
  mutable std::mutex mutex;
  std::vector<std::string> warnings;
};

MediaSource::MediaSource(std::filesystem::path path)
    : shared_(std::make_shared<Shared>()), max_seconds_(default_max_media_seconds()) {
  shared_->name = path.string();
  shared_->path = std::move(path);
}

MediaSource MediaSource::from_bytes(std::string bytes, std::string name) {
  MediaSource s{std::filesystem::path()};
  s.shared_->bytes = std::move(bytes);
  s.shared_->name = std::move(name);
  s.shared_->in_memory = true;
  return s;
}

const std::string& MediaSource::name() const { return shared_->name; }
std::string MediaSource::stem() const { return std::filesystem::path(shared_->name).stem().string(); }
bool MediaSource::in_memory() const { return shared_->in_memory; }
const std::filesystem::path& MediaSource::path() const { return shared_->path; }
const std::string& MediaSource::bytes() const { return shared_->bytes; }
double MediaSource::max_seconds() const { return max_seconds_; }

MediaSource& MediaSource::with_max_seconds(double seconds) {
  if (!(seconds > 0)) throw std::invalid_argument("MediaSource::with_max_seconds: seconds must be positive");
  max_seconds_ = seconds;
  return *this;
}

void MediaSource::warn(const std::string& message) const {
  const std::string line = shared_->name + ": " + message;
  {
    std::lock_guard lock(shared_->mutex);
    auto& w = shared_->warnings;
    if (std::find(w.begin(), w.end(), line) != w.end()) return;
    w.push_back(line);
  }
  if (first_time_logged(line)) logger().warn("{}", line);
}

std::vector<std::string> MediaSource::warnings() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->warnings;
}

}  // namespace talkhead
