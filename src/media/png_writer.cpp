// PNG encoding through FFmpeg's png encoder (RGB24 as it is: no conversion), so that the
// program needs no image-codec library of its own.
#include <stdexcept>

#include "media/ffmpeg_util.hpp"
#include "media/media.hpp"

namespace talkhead {
using namespace ffmpeg;

std::string encode_png(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.data.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("encode_png: image size and data differ");
  const AVCodec* codec = ffmpeg::lib().avcodec_find_encoder(AV_CODEC_ID_PNG);
  if (!codec) throw std::runtime_error("no PNG encoder in this FFmpeg");
  CodecPtr enc(ffmpeg::lib().avcodec_alloc_context3(codec));
  enc->width = image.width;
  enc->height = image.height;
  enc->pix_fmt = AV_PIX_FMT_RGB24;
  enc->time_base = {1, 25};
  if (int err = ffmpeg::lib().avcodec_open2(enc.get(), codec, nullptr); err < 0)
    throw std::runtime_error("cannot open the PNG encoder (" + error_text(err) + ")");
  FramePtr frame(ffmpeg::lib().av_frame_alloc());
  frame->format = AV_PIX_FMT_RGB24;
  frame->width = image.width;
  frame->height = image.height;
  // The frame borrows the image's rows; the encoder only reads them.
  frame->data[0] = const_cast<std::uint8_t*>(image.data.data());
  frame->linesize[0] = image.width * 3;
  PacketPtr pkt(ffmpeg::lib().av_packet_alloc());
  if (int err = ffmpeg::lib().avcodec_send_frame(enc.get(), frame.get()); err < 0)
    throw std::runtime_error("PNG encoding failed (" + error_text(err) + ")");
  ffmpeg::lib().avcodec_send_frame(enc.get(), nullptr);
  std::string out;
  while (ffmpeg::lib().avcodec_receive_packet(enc.get(), pkt.get()) >= 0) {
    out.append(reinterpret_cast<const char*>(pkt->data), static_cast<std::size_t>(pkt->size));
    ffmpeg::lib().av_packet_unref(pkt.get());
  }
  if (out.empty()) throw std::runtime_error("PNG encoding gave no data");
  return out;
}

}  // namespace talkhead
