// Rhubarb's TSV: "start<TAB>shape" per cue, then the end time with the idle shape (X, or A
// without extended shapes, as Rhubarb converts it to the target shape set).
#include "cues/cue_exporter.hpp"

namespace talkhead {
namespace {

class TsvExporter : public CueExporter {
 public:
  std::string name() const override { return "tsv"; }
  std::string extension() const override { return ".tsv"; }
  std::string text(const CueTrack& track, const CueMetadata& m) const override {
    const auto& cues = track.mouth;
    std::string out;
    for (const auto& c : cues) out += cue_time(c.start) + "\t" + c.shape + "\n";
    out += cue_time(m.duration) + "\t" + m.idle + "\n";
    return out;
  }
};

}  // namespace

std::unique_ptr<CueExporter> make_tsv_exporter() { return std::make_unique<TsvExporter>(); }

}  // namespace talkhead
