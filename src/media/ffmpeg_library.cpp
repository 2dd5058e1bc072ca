#include "media/ffmpeg_library.hpp"

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace talkhead::ffmpeg {
namespace {

struct Handles {
  void* avutil = nullptr;
  void* swresample = nullptr;
  void* swscale = nullptr;
  void* avcodec = nullptr;
  void* avformat = nullptr;
};

// libNAME.so.MAJOR: the ABI the headers describe.
void* open_library(const char* name, int major) {
  const std::string soname = std::string("lib") + name + ".so." + std::to_string(major);
  void* h = dlopen(soname.c_str(), RTLD_LAZY | RTLD_LOCAL);
  if (!h) throw std::runtime_error("FFmpeg: cannot load " + soname + " (" + dlerror() + ")");
  return h;
}

Library load() {
  Handles h;
  h.avutil = open_library("avutil", LIBAVUTIL_VERSION_MAJOR);
  h.swresample = open_library("swresample", LIBSWRESAMPLE_VERSION_MAJOR);
  h.swscale = open_library("swscale", LIBSWSCALE_VERSION_MAJOR);
  h.avcodec = open_library("avcodec", LIBAVCODEC_VERSION_MAJOR);
  h.avformat = open_library("avformat", LIBAVFORMAT_VERSION_MAJOR);
  Library lib;
#define TALKHEAD_FFMPEG_RESOLVE(library, name)                                                    \
  lib.name = reinterpret_cast<decltype(&::name)>(dlsym(h.library, #name));                        \
  if (!lib.name) throw std::runtime_error("FFmpeg: lib" #library " has no function " #name);
  TALKHEAD_FFMPEG_FUNCTIONS(TALKHEAD_FFMPEG_RESOLVE)
#undef TALKHEAD_FFMPEG_RESOLVE
  lib.av_log_set_level(AV_LOG_FATAL);
  return lib;
}

}  // namespace

const Library& lib() {
  static const Library loaded = load();  // the handles stay open for the process's life
  return loaded;
}

}  // namespace talkhead::ffmpeg

namespace talkhead {
void load_media_libraries() { ffmpeg::lib(); }
}  // namespace talkhead
