// The frame rate of everything per frame in talkhead: features, labels, AAM fits, synthesis
// and rendered video all run at the video rate of the corpus (GRID: 25 Hz, one frame = one
// 40 ms MFCC hop).
#pragma once

namespace talkhead {
inline constexpr double kFrameRate = 25.0;
}  // namespace talkhead
