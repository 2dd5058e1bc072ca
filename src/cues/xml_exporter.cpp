// Rhubarb's XML: <rhubarbResult> with <metadata> and <mouthCues><mouthCue start= end=>X</mouthCue>.
#include "cues/cue_exporter.hpp"

namespace talkhead {
namespace {

std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

class XmlExporter : public CueExporter {
 public:
  std::string name() const override { return "xml"; }
  std::string extension() const override { return ".xml"; }
  std::string text(const CueTrack& track, const CueMetadata& m) const override {
    const auto& cues = track.mouth;
    std::string out = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n    <soundFile>" +
                      escaped(m.sound_file) + "</soundFile>\n    <duration>" + cue_time(m.duration) +
                      "</duration>\n  </metadata>\n  <mouthCues>\n";
    for (const auto& c : cues)
      out += "    <mouthCue start=\"" + cue_time(c.start) + "\" end=\"" + cue_time(c.end) + "\">" + c.shape +
             "</mouthCue>\n";
    return out + "  </mouthCues>\n</rhubarbResult>\n";
  }
};

}  // namespace

std::unique_ptr<CueExporter> make_xml_exporter() { return std::make_unique<XmlExporter>(); }

}  // namespace talkhead
