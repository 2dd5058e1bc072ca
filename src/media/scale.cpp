// Image scaling through libswscale (bicubic), into padded frames: swscale's SIMD paths read
// and write past a tightly packed row.
#include <algorithm>
#include <stdexcept>

#include "media/ffmpeg_util.hpp"
#include "media/media.hpp"

namespace talkhead {
using namespace ffmpeg;

namespace {

FramePtr rgb_frame(int width, int height) {
  FramePtr f(ffmpeg::lib().av_frame_alloc());
  f->format = AV_PIX_FMT_RGB24;
  f->width = width;
  f->height = height;
  if (ffmpeg::lib().av_frame_get_buffer(f.get(), 64) < 0) throw std::runtime_error("scale_image: out of memory");
  return f;
}

}  // namespace

RgbImage scale_image(const RgbImage& image, int width, int height) {
  if (image.width <= 0 || image.height <= 0 ||
      image.data.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("scale_image: image size and data differ");
  if (width <= 0 || height <= 0) throw std::invalid_argument("scale_image: the new size must be positive");
  FramePtr src = rgb_frame(image.width, image.height), dst = rgb_frame(width, height);
  for (int y = 0; y < image.height; ++y)
    std::copy_n(image.data.data() + static_cast<std::size_t>(y) * image.width * 3, image.width * 3,
                src->data[0] + static_cast<std::ptrdiff_t>(y) * src->linesize[0]);
  SwsPtr sws(ffmpeg::lib().sws_getContext(image.width, image.height, AV_PIX_FMT_RGB24, width, height,
                                          AV_PIX_FMT_RGB24, SWS_BICUBIC, nullptr, nullptr, nullptr));
  if (!sws) throw std::runtime_error("scale_image: swscale refused the sizes");
  ffmpeg::lib().sws_scale(sws.get(), src->data, src->linesize, 0, image.height, dst->data, dst->linesize);
  RgbImage out;
  out.width = width;
  out.height = height;
  out.data.resize(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y)
    std::copy_n(dst->data[0] + static_cast<std::ptrdiff_t>(y) * dst->linesize[0], width * 3,
                out.data.data() + static_cast<std::size_t>(y) * width * 3);
  return out;
}

}  // namespace talkhead
