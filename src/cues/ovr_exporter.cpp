// OVRLipSync's 15 visemes as timed JSON, the shape browser avatar players take (for instance
// TalkingHead's speakAudio): {"visemes": [names], "vtimes": [ms], "vdurations": [ms]}.
#include <cmath>

#include "cues/cue_exporter.hpp"

namespace talkhead {
namespace {

std::string milliseconds(double seconds) { return std::to_string(std::lround(seconds * 1000.0)); }

class OvrExporter : public CueExporter {
 public:
  std::string name() const override { return "ovr"; }
  std::string extension() const override { return ".visemes.json"; }
  std::string text(const CueTrack& track, const CueMetadata&) const override {
    std::string names, times, durations;
    for (const auto& c : track.visemes) {
      const char* sep = names.empty() ? "" : ", ";
      names += sep + std::string("\"") + ovr_viseme_names()[c.viseme] + "\"";
      times += sep + milliseconds(c.start);
      // From the rounded times, so that each cue ends where the next begins.
      durations += sep + std::to_string(std::lround(c.end * 1000.0) - std::lround(c.start * 1000.0));
    }
    return "{\n  \"visemes\": [" + names + "],\n  \"vtimes\": [" + times + "],\n  \"vdurations\": [" + durations +
           "]\n}\n";
  }
};

}  // namespace

std::unique_ptr<CueExporter> make_ovr_exporter() { return std::make_unique<OvrExporter>(); }

}  // namespace talkhead
