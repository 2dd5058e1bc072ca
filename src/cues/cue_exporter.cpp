#include "cues/cue_exporter.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace talkhead {

const std::vector<std::unique_ptr<CueExporter>>& cue_exporters() {
  static const std::vector<std::unique_ptr<CueExporter>> all = [] {
    std::vector<std::unique_ptr<CueExporter>> v;
    v.push_back(make_tsv_exporter());
    v.push_back(make_json_exporter());
    v.push_back(make_xml_exporter());
    v.push_back(make_dat_exporter());
    v.push_back(make_ovr_exporter());
    return v;
  }();
  return all;
}

const CueExporter& cue_exporter(const std::string& format) {
  std::string names;
  for (const auto& e : cue_exporters()) {
    if (e->name() == format) return *e;
    names += (names.empty() ? "" : ", ") + e->name();
  }
  throw InputError("format", "no cue format '" + format + "' (formats: " + names + ")");
}

std::string cue_time(double seconds) { return fmt::format("{:.2f}", seconds); }

}  // namespace talkhead
