// Audio decoded a piece at a time: demuxer, decoder and resampler advanced only as far as the
// samples asked for, so a long file needs memory for one packet, not for its whole track.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>

#include "core/error.hpp"
#include "media/ffmpeg_util.hpp"
#include "media/media.hpp"
#include "media/media_policy.hpp"

namespace talkhead {
using namespace ffmpeg;

struct AudioReader::Impl {
  std::optional<MediaSource> source;  // a file or bytes (not for samples in memory)
  std::string path;
  int sample_rate = 16000;
  // In-memory source (AudioReader(const Audio&)).
  const Audio* memory = nullptr;
  std::size_t memory_at = 0;
  // File source.
  FormatPtr fmt;
  CodecPtr dec;
  SwrPtr swr;
  PacketPtr pkt;
  FramePtr frame;
  int stream = -1;
  // What the resampler was set up for: it reads a frame's planes as these say.
  int in_rate = 0, in_format = -1, in_channels = 0;
  bool demuxed = false, flushed = false, drained = false;
  std::vector<float> pending;  // converted samples not yet handed out
  std::size_t pending_at = 0;
  std::size_t delivered = 0;
  std::size_t produced = 0;  // samples converted so far (delivered or pending)
  std::size_t max_samples = 0;  // the source's max_seconds at the output rate

  // The stream's duration as its header states it (for the truncation check), or with
  // `hint` also the container's for a file of several streams and a bit-rate estimate (for a
  // reservation, which the file's size caps anyway).
  double header_seconds(bool hint = false) const {
    if (hint && fmt->duration != AV_NOPTS_VALUE && fmt->duration > 0) return static_cast<double>(fmt->duration) / AV_TIME_BASE;
    return stated_seconds(fmt.get(), fmt->streams[stream]);
  }

  void convert(const uint8_t** in, int in_count) {
    const int cap = ffmpeg::lib().swr_get_out_samples(swr.get(), in_count);
    if (cap <= 0) return;
    // Before the buffer grows: a packet that resamples past the maximum duration is refused
    // without its samples ever being held.
    if (produced + static_cast<std::size_t>(cap) > max_samples + static_cast<std::size_t>(sample_rate)) throw too_long(*source);
    const std::size_t at = pending.size();
    pending.resize(at + static_cast<std::size_t>(cap));
    auto* out = reinterpret_cast<uint8_t*>(pending.data() + at);
    const int got = ffmpeg::lib().swr_convert(swr.get(), &out, cap, in, in_count);
    if (got < 0) throw InputError(path, "audio resampling failed");
    pending.resize(at + static_cast<std::size_t>(got));
    produced += static_cast<std::size_t>(got);
    for (std::size_t k = at; k < pending.size(); ++k)
      if (!std::isfinite(pending[k])) throw InputError(path, "audio decodes to non-finite samples");
  }

  // A resampler from `layout` (an unspecified or empty one: the default layout of its channel
  // count, at least one), `format` and `rate` to mono floats at sample_rate.
  void set_up_resampler(const AVChannelLayout& layout, int format, int rate) {
    // A rate of a few hertz would be resampled up by thousands: megabytes a packet from bytes.
    if (rate < kMinAudioRate || rate > kMaxAudioRate)
      throw InputError(path, "audio at " + std::to_string(rate) + " Hz (talkhead reads " +
                                 std::to_string(kMinAudioRate) + " to " + std::to_string(kMaxAudioRate) + " Hz)");
    AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;
    AVChannelLayout in_layout{};  // zeroed: av_channel_layout_copy first frees what the target holds
    if (layout.order == AV_CHANNEL_ORDER_UNSPEC || layout.nb_channels == 0)
      ffmpeg::lib().av_channel_layout_default(&in_layout, std::max(1, layout.nb_channels));
    else
      ffmpeg::lib().av_channel_layout_copy(&in_layout, &layout);
    in_rate = rate;
    in_format = format;
    in_channels = in_layout.nb_channels;
    SwrContext* raw = nullptr;
    const int err = ffmpeg::lib().swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, sample_rate, &in_layout,
                                                      static_cast<AVSampleFormat>(format), rate, 0, nullptr);
    ffmpeg::lib().av_channel_layout_uninit(&in_layout);
    swr.reset(raw);
    if (err < 0 || ffmpeg::lib().swr_init(swr.get()) < 0) throw InputError(path, "unsupported audio format");
  }

  // Every frame the decoder has ready, converted.
  void receive() {
    while (true) {
      const int err = ffmpeg::lib().avcodec_receive_frame(dec.get(), frame.get());
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return;
      if (err < 0) throw InputError(path, "corrupt stream (" + error_text(err) + ")");
      // A frame of another rate, sample format or channel count than the resampler was set up
      // for would be read past its planes: what it holds goes out, and a resampler for the
      // frame's format takes over.
      if (frame->sample_rate != in_rate || frame->format != in_format || frame->ch_layout.nb_channels != in_channels) {
        convert(nullptr, 0);
        set_up_resampler(frame->ch_layout, frame->format, frame->sample_rate);
      }
      convert(const_cast<const uint8_t**>(frame->extended_data), frame->nb_samples);
      ffmpeg::lib().av_frame_unref(frame.get());
    }
  }

  void send(AVPacket* p) {
    const int err = ffmpeg::lib().avcodec_send_packet(dec.get(), p);
    if (err < 0 && err != AVERROR_EOF && err != AVERROR(EAGAIN))
      throw InputError(path, "corrupt stream (" + error_text(err) + ")");
    receive();
  }

  // Decodes until some samples are pending or the stream has ended; false at the end.
  bool refill() {
    pending.clear();
    pending_at = 0;
    while (pending.empty()) {
      if (!demuxed) {
        const int err = ffmpeg::lib().av_read_frame(fmt.get(), pkt.get());
        if (err == AVERROR_EOF) {
          demuxed = true;
        } else if (err < 0) {
          throw InputError(path, "truncated or corrupt file (" + error_text(err) + ")");
        } else {
          if (pkt->stream_index == stream) send(pkt.get());
          ffmpeg::lib().av_packet_unref(pkt.get());
        }
      } else if (!flushed) {
        flushed = true;
        send(nullptr);
      } else if (!drained) {
        drained = true;
        convert(nullptr, 0);  // what the resampler still holds
      } else {
        check_against_header(*source, "audio", static_cast<double>(produced) / sample_rate, header_seconds());
        return false;
      }
    }
    return true;
  }
};

AudioReader::AudioReader(const MediaSource& source, int sample_rate) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.source = source;
  d.path = source.name();
  if (sample_rate <= 0) throw InputError(d.path, "requested sample rate must be positive");
  d.sample_rate = sample_rate;
  d.max_samples = static_cast<std::size_t>(std::min(source.max_seconds() * sample_rate, 1e15));
  d.fmt = open_input(source);
  d.dec = open_decoder(d.fmt.get(), AVMEDIA_TYPE_AUDIO, d.path, &d.stream);
  d.set_up_resampler(d.dec->ch_layout, d.dec->sample_fmt, d.dec->sample_rate);
  d.pkt.reset(ffmpeg::lib().av_packet_alloc());
  d.frame.reset(ffmpeg::lib().av_frame_alloc());
}

AudioReader::AudioReader(const Audio& audio, std::string name) : impl_(std::make_unique<Impl>()) {
  impl_->path = std::move(name);
  impl_->sample_rate = audio.sample_rate;
  impl_->memory = &audio;
}

AudioReader::~AudioReader() = default;
AudioReader::AudioReader(AudioReader&&) noexcept = default;

int AudioReader::sample_rate() const { return impl_->sample_rate; }

double AudioReader::expected_seconds() const {
  const Impl& d = *impl_;
  return d.memory ? d.memory->duration() : d.header_seconds(/*hint=*/true);
}

std::size_t AudioReader::source_bytes() const {
  const Impl& d = *impl_;
  if (d.memory) return d.memory->samples.size() * sizeof(float);
  if (d.source->in_memory()) return d.source->bytes().size();
  std::error_code ec;
  const auto size = std::filesystem::file_size(d.source->path(), ec);
  return ec ? 0 : static_cast<std::size_t>(size);
}

std::size_t AudioReader::read(float* out, std::size_t max) {
  Impl& d = *impl_;
  std::size_t done = 0;
  if (d.memory) {
    done = std::min(max, d.memory->samples.size() - d.memory_at);
    std::copy_n(d.memory->samples.data() + d.memory_at, done, out);
    d.memory_at += done;
  } else {
    while (done < max && (d.pending_at < d.pending.size() || d.refill())) {
      const std::size_t n = std::min(max - done, d.pending.size() - d.pending_at);
      std::memcpy(out + done, d.pending.data() + d.pending_at, n * sizeof(float));
      d.pending_at += n;
      done += n;
    }
  }
  d.delivered += done;
  if (d.source && d.delivered > d.max_samples) throw too_long(*d.source);
  if (done == 0 && max > 0 && d.delivered == 0) throw InputError(d.path, "audio stream holds no samples");
  return done;
}

double AudioReader::skip_to_end() {
  std::vector<float> piece(1 << 14);
  while (read(piece.data(), piece.size()) > 0) {
  }
  return static_cast<double>(impl_->delivered) / impl_->sample_rate;
}

Audio decode_audio(const MediaSource& source, int sample_rate) {
  AudioReader reader(source, sample_rate);
  Audio audio;
  audio.sample_rate = sample_rate;
  // The container's duration, a little over: one allocation for the whole track (growing by
  // doubling held up to three copies of a long file's samples at once), within what the file
  // can hold (a header may lie); past it the track grows.
  audio.samples.reserve(audio_reservation(reader.expected_seconds(), source.max_seconds(), reader.source_bytes(), sample_rate));
  std::vector<float> piece(1 << 16);
  while (const std::size_t got = reader.read(piece.data(), piece.size()))
    audio.samples.insert(audio.samples.end(), piece.begin(), piece.begin() + static_cast<std::ptrdiff_t>(got));
  return audio;
}

}  // namespace talkhead
