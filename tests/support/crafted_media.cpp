#include "support/crafted_media.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "media/ffmpeg_util.hpp"

namespace talkhead::test {
namespace {

using namespace talkhead::ffmpeg;

void put_be(std::string& out, std::uint32_t v, int bytes) {
  for (int b = bytes - 1; b >= 0; --b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void put_le(std::string& out, std::uint32_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}

// One FLV tag (type 8 audio, 9 video) and the size field that follows it.
void put_tag(std::string& out, int type, std::uint32_t ms, const std::string& data) {
  put_be(out, static_cast<std::uint32_t>(type), 1);
  put_be(out, static_cast<std::uint32_t>(data.size()), 3);
  put_be(out, ms & 0xffffff, 3);
  put_be(out, (ms >> 24) & 0xff, 1);
  put_be(out, 0, 3);
  out += data;
  put_be(out, static_cast<std::uint32_t>(11 + data.size()), 4);
}

void need(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(std::string("crafted_flv: ") + what);
}

// Every frame intra-coded, so any order of timestamps decodes.
std::vector<std::string> encoded_frames(const CraftedFlv& spec) {
  const AVCodec* codec = lib().avcodec_find_encoder(AV_CODEC_ID_FLV1);
  need(codec, "no FLV1 encoder");
  CodecPtr enc(lib().avcodec_alloc_context3(codec));
  enc->width = spec.width;
  enc->height = spec.height;
  enc->pix_fmt = AV_PIX_FMT_YUV420P;
  enc->time_base = {1, 1000};
  enc->gop_size = 1;
  need(lib().avcodec_open2(enc.get(), codec, nullptr) >= 0, "cannot open the encoder");
  FramePtr frame(lib().av_frame_alloc());
  frame->format = AV_PIX_FMT_YUV420P;
  frame->width = spec.width;
  frame->height = spec.height;
  need(lib().av_frame_get_buffer(frame.get(), 32) >= 0, "no frame buffer");
  PacketPtr pkt(lib().av_packet_alloc());
  std::vector<std::string> out;
  auto drain = [&] {
    while (lib().avcodec_receive_packet(enc.get(), pkt.get()) >= 0) {
      out.emplace_back(reinterpret_cast<const char*>(pkt->data), static_cast<std::size_t>(pkt->size));
      lib().av_packet_unref(pkt.get());
    }
  };
  for (std::size_t k = 0; k < spec.video_ms.size(); ++k) {
    need(lib().av_frame_make_writable(frame.get()) >= 0, "frame not writable");
    for (int y = 0; y < spec.height; ++y)
      for (int x = 0; x < spec.width; ++x)
        frame->data[0][y * frame->linesize[0] + x] = static_cast<std::uint8_t>((x * 4 + y * 2 + k * 8) & 0xff);
    for (int p = 1; p <= 2; ++p)
      for (int y = 0; y < spec.height / 2; ++y)
        for (int x = 0; x < spec.width / 2; ++x) frame->data[p][y * frame->linesize[p] + x] = 128;
    frame->pts = static_cast<int64_t>(k) * 40;
    need(lib().avcodec_send_frame(enc.get(), frame.get()) >= 0, "cannot encode");
    drain();
  }
  lib().avcodec_send_frame(enc.get(), nullptr);
  drain();
  need(out.size() == spec.video_ms.size(), "the encoder dropped frames");
  return out;
}

}  // namespace

std::vector<int> regular_ms(int frames, double fps, int start_ms) {
  std::vector<int> ms;
  for (int k = 0; k < frames; ++k) ms.push_back(start_ms + static_cast<int>(std::lround(k * 1000.0 / fps)));
  return ms;
}

std::string crafted_flv(const CraftedFlv& spec) {
  std::string out = "FLV";
  out.push_back(1);
  out.push_back(static_cast<char>(spec.audio_seconds > 0 ? 0x05 : 0x01));
  put_be(out, 9, 4);
  put_be(out, 0, 4);
  if (spec.claimed_seconds > 0) {  // onMetaData {duration: claimed}, in AMF0
    std::string meta = "\x02";
    put_be(meta, 10, 2);
    meta += "onMetaData\x08";
    put_be(meta, 1, 4);
    put_be(meta, 8, 2);
    meta += "duration";
    meta.push_back(0);
    std::uint64_t bits;
    std::memcpy(&bits, &spec.claimed_seconds, sizeof bits);
    put_be(meta, static_cast<std::uint32_t>(bits >> 32), 4);
    put_be(meta, static_cast<std::uint32_t>(bits), 4);
    meta += std::string("\x00\x00\x09", 3);
    put_tag(out, 18, 0, meta);
  }
  const auto frames = encoded_frames(spec);
  constexpr int kRate = 11025;
  const auto samples = static_cast<std::size_t>(std::lround(spec.audio_seconds * kRate));
  constexpr std::size_t kChunk = kRate / 10;  // 100 ms of audio a tag
  std::size_t next_sample = 0, next_frame = 0;
  // Interleaved by time, as a muxer would, with each stream's own timestamps.
  while (next_frame < frames.size() || next_sample < samples) {
    const double audio_ms = 1000.0 * static_cast<double>(next_sample) / kRate;
    const bool audio_next = next_sample < samples && (next_frame >= frames.size() || audio_ms <= spec.video_ms[next_frame]);
    if (audio_next) {
      std::string data(1, static_cast<char>(0x36));  // PCM little-endian, 11 kHz, 16-bit, mono
      for (std::size_t k = next_sample; k < std::min(samples, next_sample + kChunk); ++k)
        put_le(data, static_cast<std::uint16_t>(static_cast<std::int16_t>(8000 * std::sin(2 * M_PI * 220 * k / kRate))), 2);
      put_tag(out, 8, static_cast<std::uint32_t>(std::lround(audio_ms)), data);
      next_sample += kChunk;
    } else {
      put_tag(out, 9, static_cast<std::uint32_t>(spec.video_ms[next_frame]), std::string(1, static_cast<char>(0x12)) + frames[next_frame]);
      ++next_frame;
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> defective_media() {
  auto gap = regular_ms(40);
  for (int t : regular_ms(35, 25, 3'600'000)) gap.push_back(t);
  auto back = regular_ms(75);
  back[30] = 400;
  back[31] = 440;
  CraftedFlv day{{}, 3.0};
  day.claimed_seconds = 24 * 3600.0;
  return {{"gap.flv", crafted_flv({gap, 3.0})},
          {"back.flv", crafted_flv({back, 3.0})},
          {"day.flv", crafted_flv(day)},
          {"mute.flv", crafted_flv({regular_ms(75), 0})},
          {"short.flv", crafted_flv({regular_ms(75), 2.2})}};
}

std::string wav_claiming(double seconds, double claimed_seconds) {
  constexpr int kRate = 16000;
  const auto n = static_cast<std::uint32_t>(std::lround(seconds * kRate));
  const auto claimed = static_cast<std::uint32_t>(std::min(4.0e9, claimed_seconds * kRate * 2));
  std::string out = "RIFF";
  put_le(out, 36 + claimed, 4);
  out += "WAVEfmt ";
  put_le(out, 16, 4);
  put_le(out, 1, 2);  // PCM
  put_le(out, 1, 2);  // mono
  put_le(out, kRate, 4);
  put_le(out, kRate * 2, 4);
  put_le(out, 2, 2);
  put_le(out, 16, 2);
  out += "data";
  put_le(out, claimed, 4);
  for (std::uint32_t k = 0; k < n; ++k)
    put_le(out, static_cast<std::uint16_t>(static_cast<std::int16_t>(8000 * std::sin(2 * M_PI * 220.0 * k / kRate))), 2);
  return out;
}

}  // namespace talkhead::test
