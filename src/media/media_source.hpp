// Where media comes from: a file, or bytes already in memory (an upload, a Python bytes
// object), with the name every error and warning gives, the longest duration its readers
// accept, and the warnings they gave about it (the media policy's trims, media.hpp).
//
// Contract: a MediaSource is cheap to copy; copies share the bytes and the warnings. It is
// made before any reading and not changed after (with_max_seconds() first, which changes
// that copy alone), so readers on several threads may use one source at once; warn() is
// thread-safe.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace talkhead {

// The longest media accepted unless a caller says otherwise: 4 hours (an hour of speech is
// what talkhead is measured on; a longer take is probably not speech for one line).
inline constexpr double kDefaultMaxMediaSeconds = 4 * 3600.0;

// The default max_seconds() of sources made from now on (the CLI's --max-media-seconds).
// Requires seconds > 0; call before media is read on other threads.
void set_default_max_media_seconds(double seconds);
double default_max_media_seconds();

class MediaSource {
 public:
  // A file: every reader that took a path takes it as before.
  MediaSource(std::filesystem::path path);  // NOLINT(google-explicit-constructor)
  MediaSource(const char* path) : MediaSource(std::filesystem::path(path)) {}  // NOLINT
  MediaSource(const std::string& path) : MediaSource(std::filesystem::path(path)) {}  // NOLINT
  // Bytes of a media file held in memory; `name` (e.g. "upload.wav") stands for the file in
  // errors and warnings and gives the stem of what is written from it.
  static MediaSource from_bytes(std::string bytes, std::string name);

  const std::string& name() const;
  std::string stem() const;
  bool in_memory() const;
  const std::filesystem::path& path() const;  // the file (empty for bytes)
  const std::string& bytes() const;           // the bytes (empty for a file)

  // Readers refuse media longer than this (InputError naming the source).
  double max_seconds() const;
  // Requires seconds > 0; returns *this.
  MediaSource& with_max_seconds(double seconds);

  // Records a warning about this source (once however many readers give it) and logs it once
  // per process, as "NAME: message".
  void warn(const std::string& message) const;
  // The warnings recorded so far, in order, each "NAME: message".
  std::vector<std::string> warnings() const;

 private:
  struct Shared;
  std::shared_ptr<Shared> shared_;
  double max_seconds_;  // this copy's own: setting it changes no other copy
};

}  // namespace talkhead
