// Rhubarb's JSON: {"metadata": {"soundFile", "duration"}, "mouthCues": [{"start", "end", "value"}]}.
#include <nlohmann/json.hpp>

#include "cues/cue_exporter.hpp"

namespace talkhead {
namespace {

class JsonExporter : public CueExporter {
 public:
  std::string name() const override { return "json"; }
  std::string extension() const override { return ".json"; }
  std::string text(const CueTrack& track, const CueMetadata& m) const override {
    const auto& cues = track.mouth;
    // Written by hand to keep Rhubarb's two-decimal times (a JSON library prints doubles in full).
    std::string out = "{\n  \"metadata\": {\n    \"soundFile\": " + nlohmann::json(m.sound_file).dump() +
                      ",\n    \"duration\": " + cue_time(m.duration) + "\n  },\n  \"mouthCues\": [\n";
    for (std::size_t k = 0; k < cues.size(); ++k)
      out += "    { \"start\": " + cue_time(cues[k].start) + ", \"end\": " + cue_time(cues[k].end) +
             ", \"value\": \"" + cues[k].shape + "\" }" + (k + 1 < cues.size() ? ",\n" : "\n");
    return out + "  ]\n}\n";
  }
};

}  // namespace

std::unique_ptr<CueExporter> make_json_exporter() { return std::make_unique<JsonExporter>(); }

}  // namespace talkhead
