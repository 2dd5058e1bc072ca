// talkhead stream: live audio in (raw PCM on standard input, or a media file), one JSON line
// per 40 ms frame out, each written and flushed as soon as it is decided.
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {
namespace {

struct StreamCommand {
  std::string model, input = "-", format = "s16le", output = "jsonl";
  int rate = 16000;
  bool realtime = false;
};

// Frames to standard output, flushed one by one; a closed pipe is an error, not a signal.
class FrameWriter {
 public:
  explicit FrameWriter(bool cues) : cues_(cues) {}
  void write(const std::vector<StreamFrame>& frames) {
    for (const auto& f : frames) {
      if (cues_) {
        if (f.cue != last_) put(fmt::format("{:.2f}\t{}\n", f.time, f.cue));
        last_ = f.cue;
        end_ = f.time + 0.04;
        continue;
      }
      put(stream_frame_json(f) + "\n");
    }
  }
  void close() {
    if (cues_ && last_) put(fmt::format("{:.2f}\tX\n", end_));
  }

 private:
  void put(const std::string& s) {
    if (std::fwrite(s.data(), 1, s.size(), stdout) != s.size() || std::fflush(stdout) != 0)
      throw InputError("standard output", std::string("cannot be written (") + std::strerror(errno) + ")");
  }
  bool cues_;
  char last_ = 0;
  double end_ = 0;
};

// Raw little-endian PCM from standard input, converted as it comes; a sample cut by the end
// of the input is an error.
void stream_stdin(StreamAnimator& animator, FrameWriter& out, bool f32) {
  const std::size_t width = f32 ? 4 : 2;
  std::vector<unsigned char> bytes;
  std::vector<float> samples;
  unsigned char buf[8192];
  while (true) {
    const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError("standard input", std::string("cannot be read (") + std::strerror(errno) + ")");
    if (n == 0) break;
    bytes.insert(bytes.end(), buf, buf + n);
    const std::size_t whole = bytes.size() / width * width;
    if (f32) {
      samples.clear();
      for (std::size_t i = 0; i < whole; i += width) {
        float v;
        std::memcpy(&v, &bytes[i], 4);
        if (!std::isfinite(v)) throw InputError("standard input", "holds a sample that is not a finite number");
        samples.push_back(v);
      }
    } else {
      samples_of_s16le(reinterpret_cast<const char*>(bytes.data()), whole / 2, samples);
    }
    bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(whole));
    out.write(animator.push(samples.data(), samples.size()));
  }
  if (!bytes.empty())
    throw InputError("standard input", fmt::format("ends inside a sample ({} stray byte(s) for {}-byte samples)",
                                                   bytes.size(), width));
}

int run_stream(const StreamCommand& c) {
  if (c.format != "s16le" && c.format != "f32le") throw UsageError("--format must be s16le or f32le");
  if (c.output != "jsonl" && c.output != "cues") throw UsageError("--output must be jsonl or cues");
  if (c.rate != 16000)
    throw UsageError("--rate " + std::to_string(c.rate) + ": the model's audio is 16000 Hz; resample the input");
  if (c.realtime && c.input == "-") throw UsageError("--realtime paces a file given by --input");
  ::signal(SIGPIPE, SIG_IGN);  // a closed reader is reported by the write that fails
  const TalkingHeadModel model = TalkingHeadModel::load(c.model);
  std::unique_ptr<StreamAnimator> live;
  try {
    live = std::make_unique<StreamAnimator>(model);
  } catch (const InputError& e) {
    throw InputError(c.model, e.problem());  // a model without dnn-stream is named as the file
  }
  StreamAnimator& animator = *live;
  FrameWriter out(c.output == "cues");
  if (c.input == "-") {
    stream_stdin(animator, out, c.format == "f32le");
    out.write(animator.finish());
  } else {
    stream_media(animator, c.input, c.realtime, [&](const std::vector<StreamFrame>& f) { out.write(f); });
  }
  out.close();
  return 0;
}

}  // namespace

void add_stream_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<StreamCommand>();
  auto* cmd = app.add_subcommand("stream", "Animate live audio: one JSON line per 40 ms frame as soon as it is decided");
  cmd->add_option("--model", c->model, "Model file (with dnn-stream: trained by this talkhead)")->required();
  cmd->add_option("--input", c->input, "Raw PCM on standard input (-), or a media file")->capture_default_str();
  cmd->add_option("--rate", c->rate, "Sample rate of the raw PCM (the model's: 16000)")->capture_default_str();
  cmd->add_option("--format", c->format, "Raw PCM samples: s16le or f32le (mono)")->capture_default_str();
  cmd->add_flag("--realtime", c->realtime, "Pace a --input file at real time");
  cmd->add_option("--output", c->output, "jsonl (a line per frame) or cues (t<TAB>shape when the shape changes)")
      ->capture_default_str();
  actions.push_back({cmd, [c] { return run_stream(*c); }});
}

}  // namespace talkhead::cli
