// Moho's switch data (.dat): "MohoSwitch1", then "FRAME SHAPE" per cue, frames counted from 1
// at the metadata's frame rate; of cues starting in one frame the last is kept.
#include <cmath>

#include "cues/cue_exporter.hpp"

namespace talkhead {
namespace {

class DatExporter : public CueExporter {
 public:
  std::string name() const override { return "dat"; }
  std::string extension() const override { return ".dat"; }
  std::string text(const CueTrack& track, const CueMetadata& m) const override {
    const auto& cues = track.mouth;
    std::vector<std::pair<long, char>> keys;
    for (const auto& c : cues) {
      const long frame = std::lround(c.start * m.fps) + 1;
      if (!keys.empty() && keys.back().first == frame) keys.back().second = c.shape;
      else keys.emplace_back(frame, c.shape);
    }
    std::string out = "MohoSwitch1\n";
    for (const auto& [frame, shape] : keys) out += std::to_string(frame) + " " + shape + "\n";
    return out;
  }
};

}  // namespace

std::unique_ptr<CueExporter> make_dat_exporter() { return std::make_unique<DatExporter>(); }

}  // namespace talkhead
