// The media policy: what talkhead accepts of media whose streams disagree with each other or
// with their header, and the bounds every reader keeps, so that no file can make a reader
// crash, hang or take memory out of proportion to what it holds.
//
// - Audio and video may differ in length by two frames (80 ms) without a word. Beyond that
//   and up to max(2 s, 2 % of the longer) both are trimmed to their overlap with a warning
//   naming the file (MediaSource::warn: stderr, and the JSON of the command); more is an
//   InputError.
// - A stream that ends before its header's stated duration is held to the same rule: more
//   than two frames short, a warning; more than the tolerance, an InputError (truncated).
//   A duration the container only estimated from its bit rate is not a statement.
// - Video frame times must increase: a frame stamped at or before the previous one is dropped
//   (a warning counts them); a jump of more than kMaxTimestampJumpSeconds is an InputError.
//   Within that, frames are resampled to the target rate by nearest time.
// - Media longer than MediaSource::max_seconds() (4 h unless set) is an InputError; frames
//   larger than kMaxFramePixels, or more decoded video than kMaxDecodedVideoBytes held at once
//   (decode_video; reading frame by frame holds one), too.
#pragma once
#include <cstddef>
#include <string>

#include "core/error.hpp"
#include "media/media_source.hpp"

namespace talkhead {

inline constexpr double kMaxTimestampJumpSeconds = 2.0;
inline constexpr long long kMaxFramePixels = 4096LL * 4096;
inline constexpr double kMaxDecodedVideoBytes = 4.0 * 1024 * 1024 * 1024;
// Audio sample rates read (a rate of a few hertz, resampled to 16 kHz, would turn a packet of
// bytes into megabytes of samples).
inline constexpr int kMinAudioRate = 1000;
inline constexpr int kMaxAudioRate = 768000;
// Streams this many frames apart agree (the MFCC mirrors the audio's edge over them).
inline constexpr int kAgreeingFrames = 2;

// How far two lengths may differ and still be trimmed to their overlap: max(2 s, 2 % of the
// longer).
double length_tolerance_seconds(double longer_seconds);

// The frame count at `fps` of media with `video_frames` frames of video and `audio_seconds` of
// audio under the policy: the video's count when they agree, their overlap (with a warning on
// `source`) within the tolerance; InputError naming the source beyond it.
std::size_t reconcile_frames(const MediaSource& source, std::size_t video_frames, double audio_seconds, double fps);

// Holds a stream ("audio" or "video") of `decoded_seconds` to its header's `header_seconds`
// (0: the header states none): a warning or an InputError as the policy says.
void check_against_header(const MediaSource& source, const std::string& kind, double decoded_seconds,
                          double header_seconds);

// Samples to reserve for a track whose header claims `claimed_seconds` (0: no claim), at most
// `max_seconds` long, read from `bytes` bytes (0: unknown), at `rate`: the claim and 1 % over,
// capped by the maximum and by what the bytes can hold (8 samples a byte: any codec above
// 16 kbit/s at 16 kHz), so a lying header reserves nothing out of proportion to the file.
std::size_t audio_reservation(double claimed_seconds, double max_seconds, std::size_t bytes, int rate);

// The error for media longer than source.max_seconds().
InputError too_long(const MediaSource& source);

// "3.00 s", for messages.
std::string seconds_text(double seconds);

}  // namespace talkhead
