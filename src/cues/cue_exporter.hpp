// Cue file formats. Each format is one CueExporter in its own file; adding one is that file
// and a line in cue_exporter.cpp's list (static libraries would drop self-registering files).
//
// Contract: text() requires contiguous cues from 0 to metadata.duration (cues_from_phones,
// cues_from_mouth and viseme_cues give them) and returns the whole file; times are written in
// seconds with two decimals (Rhubarb's convention), milliseconds for OVR visemes, frames at
// metadata.fps for frame-based formats.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "cues/mouth_cues.hpp"
#include "cues/ovr_visemes.hpp"

namespace talkhead {

struct CueMetadata {
  std::string sound_file;  // as the user named it
  double duration = 0;     // seconds
  double fps = 24;         // frame-based formats (Moho .dat)
  char idle = 'X';         // the closing shape Rhubarb's TSV ends with (CueOptions::idle_shape)
};

// What the exporters write from: Rhubarb's mouth shapes and OVRLipSync's visemes, both
// covering the audio.
struct CueTrack {
  std::vector<MouthCue> mouth;
  std::vector<VisemeCue> visemes;
};

class CueExporter {
 public:
  virtual ~CueExporter() = default;
  virtual std::string name() const = 0;       // the --format value
  virtual std::string extension() const = 0;  // with the dot
  virtual std::string text(const CueTrack& track, const CueMetadata& metadata) const = 0;
};

// Every format, in a fixed order: tsv, json, xml, dat, ovr.
const std::vector<std::unique_ptr<CueExporter>>& cue_exporters();
// The exporter of `format`; InputError("format", ...) listing the formats for another name.
const CueExporter& cue_exporter(const std::string& format);

// Seconds with two decimals, as Rhubarb writes them ("1.20").
std::string cue_time(double seconds);

// The exporters' factories (one per format file).
std::unique_ptr<CueExporter> make_tsv_exporter();
std::unique_ptr<CueExporter> make_json_exporter();
std::unique_ptr<CueExporter> make_xml_exporter();
std::unique_ptr<CueExporter> make_dat_exporter();
std::unique_ptr<CueExporter> make_ovr_exporter();

}  // namespace talkhead
