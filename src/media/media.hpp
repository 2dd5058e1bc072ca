// Media I/O through FFmpeg's libraries: decode audio and video, write MP4.
//
// Contract: every reader takes a MediaSource (a path, or bytes in memory) and either returns
// a fully decoded result or throws InputError("NAME: problem") — missing file, not media, no
// such stream, corrupt data, or media outside the policy of media/media_policy.hpp (which
// also says what is trimmed with a warning). No input makes a reader crash, hang, or hold
// more than its bounds (tests/media, fuzz/fuzz_media.cpp).
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>
#include "core/frame_rate.hpp"
#include "media/media_policy.hpp"
#include "media/media_source.hpp"

namespace talkhead {

struct Audio {
  int sample_rate = 16000;
  std::vector<float> samples;  // mono, in [-1, 1]
  double duration() const { return sample_rate ? static_cast<double>(samples.size()) / sample_rate : 0.0; }
};

// 8-bit RGB, row-major, 3 bytes per pixel, no padding.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;
  std::uint8_t* pixel(int x, int y) { return &data[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const std::uint8_t* pixel(int x, int y) const { return &data[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

struct VideoFrame {
  double time = 0.0;  // presentation time in seconds from the stream's start
  RgbImage image;
};

struct Video {
  double source_fps = 0.0;  // the stream's own frame rate
  double fps = 25.0;        // the rate of `frames`
  int width = 0;
  int height = 0;
  std::vector<VideoFrame> frames;
  double duration() const { return fps > 0 ? frames.size() / fps : 0.0; }
};

struct VideoDecodeOptions {
  double target_fps = kFrameRate;
  // When false, frames are counted and timed but carry no pixels (fast probing).
  bool pixels = true;
  // Bounds (media_policy.hpp): a larger frame, or more decoded frames, is an InputError.
  long long max_frame_pixels = kMaxFramePixels;
  double max_decoded_bytes = kMaxDecodedVideoBytes;
};

// Decodes the first audio stream, downmixed to mono and resampled to `sample_rate`.
Audio decode_audio(const MediaSource& source, int sample_rate = 16000);

// The same samples as decode_audio, a piece at a time: memory for one packet, not the track.
// Errors as decode_audio's (InputError naming the file), each from the read() that meets it.
class AudioReader {
 public:
  explicit AudioReader(const MediaSource& source, int sample_rate = 16000);
  // Samples already in memory (`audio` must outlive the reader); `name` is for errors (no
  // samples at all is the same InputError at the first read).
  explicit AudioReader(const Audio& audio, std::string name = "audio");
  ~AudioReader();
  AudioReader(AudioReader&&) noexcept;
  int sample_rate() const;
  // The duration the container states (0 when it states none): a hint, not a promise.
  double expected_seconds() const;
  // The size of what is read, in bytes (0 when unknown): bounds what a header may claim.
  std::size_t source_bytes() const;
  // Up to `max` samples into `out`, fewer only at the end of the track (0 once it has ended).
  std::size_t read(float* out, std::size_t max);
  // Reads and drops what is left; returns the duration of the whole track (every sample read).
  double skip_to_end();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Decodes the first video stream to RGB frames at target_fps: a source at exactly twice the
// target keeps every other frame (as the paper did for 50 fps); any other rate is resampled
// by taking, for each output time k/target_fps, the source frame nearest in time.
// Frame times and sizes are held to the media policy (dropped, resampled or refused).
Video decode_video(const MediaSource& source, const VideoDecodeOptions& options = {});

// The frames decode_video returns, exactly, one at a time: sink(k, frame) receives output frame
// k for k = 0, 1, ... in order and may move it away; it returns false to stop the reading.
// Memory holds one frame however long the video (max_decoded_bytes does not apply): the source
// is read twice, its frame times first (to choose the frames), then the pixels of the chosen.
// Returns the video's rates and size with no frames; errors as decode_video's.
Video for_each_video_frame(const MediaSource& source, const std::function<bool(std::size_t, VideoFrame&)>& sink,
                           const VideoDecodeOptions& options = {});

// decode_video's first frame (every resampling starts with the stream's first), reading no
// further than it.
RgbImage first_video_frame(const MediaSource& source);

// `image` scaled to width x height (bicubic, libswscale); std::invalid_argument when the
// image's data does not match its size or the new size is not positive.
RgbImage scale_image(const RgbImage& image, int width, int height);

// x264's constant rate factor: 20 is visually clean; 0 is lossless (about 17 times the bytes
// for GRID's frames).
inline constexpr int kDefaultCrf = 20;

// Writes an MP4 (H.264 video, yuv420p, at `crf`; AAC audio when `audio` is non-null)
// atomically. All frames must have one size; an odd width or height is stretched by one pixel
// (yuv420p). A crf outside [0, 51] is std::invalid_argument (a caller's error), and nothing is
// written.
void write_mp4(const std::filesystem::path& path, const std::vector<RgbImage>& frames, double fps,
               const Audio* audio, int crf = kDefaultCrf);
// The same with frames made on demand: frame(k) is called once for k = 0, 1, ..., count - 1,
// in order, as the encoder needs it, so a long video needs no more memory than one frame.
void write_mp4(const std::filesystem::path& path, std::size_t count, const std::function<RgbImage(std::size_t)>& frame,
               double fps, const Audio* audio, int crf = kDefaultCrf);
// The same with the audio track read as it is encoded (nullptr: no audio): a long video and
// its sound need memory for a frame and a packet.
void write_mp4(const std::filesystem::path& path, std::size_t count, const std::function<RgbImage(std::size_t)>& frame,
               double fps, AudioReader* audio, int crf = kDefaultCrf);

// The PNG file of an image (8-bit RGB, FFmpeg's encoder); std::invalid_argument when the
// image's data does not match its size.
std::string encode_png(const RgbImage& image);

// A WAV file of `audio`: mono 16-bit PCM at its rate, samples clamped to [-1, 1].
std::string encode_wav(const Audio& audio);

// Loads FFmpeg's libraries now instead of at the first media call (they are opened on first
// use, so commands without media start fast); std::runtime_error if they cannot be loaded.
void load_media_libraries();

// True if the file has an audio stream (no decoding).
bool has_audio_stream(const MediaSource& source);
bool has_video_stream(const MediaSource& source);
// The longest stream's length as the headers state it, in seconds, without decoding (0 when
// no stream states one reliably). A hint for planning work, never a measure: the media
// policy decides a file's frames from what decodes. InputError when the file cannot be opened.
double stated_media_seconds(const MediaSource& source);

// The number of frames at `fps` the media is made of: its video frames when it has a video
// stream (InputError when that stream has no frames) reconciled with its `audio_seconds` by
// the media policy (reconcile_frames: the overlap, with a warning, when they differ), else
// ceil(audio_seconds * fps). Every per-frame quantity (features, labels, fits) has this many
// rows; a longer video's fits are cut to it.
std::size_t media_frame_count(const MediaSource& source, double audio_seconds, double fps = kFrameRate);

}  // namespace talkhead
