#include "cues/mouth_cues.hpp"

#include <algorithm>
#include <map>

#include "core/error.hpp"

namespace talkhead {
namespace {

// Columns of the mouth controls (mouth_controls.hpp: lip opening first, rounding fourth).
constexpr Eigen::Index kOpeningColumn = 0, kRoundingColumn = 3;

bool allowed(const CueOptions& o, char shape) {
  return shape < 'G' || o.extended_shapes.find(shape) != std::string::npos;
}

// A letter of the basic set for an extended one the options leave out.
char fallback(const CueOptions& o, char shape) {
  if (allowed(o, shape)) return shape;
  return shape == 'G' ? 'B' : shape == 'H' ? 'C' : 'A';
}

bool rounded(char shape) { return shape == 'E' || shape == 'F'; }

// Neighbouring cues of one shape become one.
std::vector<MouthCue> merged(const std::vector<MouthCue>& in) {
  std::vector<MouthCue> out;
  for (const auto& c : in) {
    if (c.end <= c.start) continue;
    if (!out.empty() && out.back().shape == c.shape) out.back().end = c.end;
    else out.push_back(c);
  }
  return out;
}

// Gaps (before, between and after the cues) idle, neighbours of one shape joined, cues too
// short to see merged into the longer neighbour.
std::vector<MouthCue> finished(const std::vector<MouthCue>& cues, double duration, const CueOptions& o) {
  std::vector<MouthCue> full;
  double t = 0;
  for (const auto& c : cues) {
    if (c.start > t) full.push_back({t, c.start, fallback(o, 'X')});
    full.push_back({std::max(c.start, t), c.end, c.shape});
    t = std::max(t, c.end);
  }
  if (t < duration) full.push_back({t, duration, fallback(o, 'X')});
  full = merged(full);
  // Cues too short to see join the longer neighbour; closures stay (a B, P or M must show).
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t k = 0; k < full.size() && full.size() > 1; ++k) {
      const auto& c = full[k];
      if (c.end - c.start >= o.min_duration || c.shape == 'A') continue;
      const bool left = k > 0 && (k + 1 == full.size() || full[k - 1].end - full[k - 1].start >=
                                                             full[k + 1].end - full[k + 1].start);
      if (left) full[k - 1].end = c.end;
      else full[k + 1].start = c.start;
      full.erase(full.begin() + static_cast<std::ptrdiff_t>(k));
      full = merged(full);
      changed = true;
      break;
    }
  }
  return full;
}

}  // namespace

void CueOptions::validate() const {
  for (char c : extended_shapes)
    if (c != 'G' && c != 'H' && c != 'X')
      throw InputError("cues", std::string("extended shapes are G, H and X, not '") + c + "'");
  if (!(min_duration >= 0 && min_duration < 1)) throw InputError("cues", "minimum cue duration must be in [0, 1) s");
  if (!(0 < open_c && open_c < open_d && open_d <= 1 && 0 < round_e && round_e <= round_f && round_f <= 1))
    throw InputError("cues", "mouth thresholds need 0 < open_c < open_d <= 1 and 0 < round_e <= round_f <= 1");
}

char phone_shape(const std::string& phone) {
  static const std::map<std::string, char> table = {
      {"SIL", 'X'}, {"P", 'A'},  {"B", 'A'},  {"M", 'A'},  {"F", 'G'},  {"V", 'G'},  {"L", 'H'},
      {"AA", 'D'},  {"AY", 'D'}, {"AW", 'D'}, {"AE", 'C'}, {"EH", 'C'}, {"AH", 'C'}, {"EY", 'C'},
      {"IY", 'B'},  {"IH", 'B'}, {"AO", 'E'}, {"ER", 'E'}, {"UH", 'E'}, {"OY", 'E'}, {"R", 'E'},
      {"UW", 'F'},  {"OW", 'F'}, {"W", 'F'}};
  const auto it = table.find(phone);
  return it == table.end() ? 'B' : it->second;  // every other consonant: teeth together
}

std::vector<MouthCue> cues_from_phones(const PhoneAlignment& phones, double duration, const CueOptions& o) {
  o.validate();
  if (!(duration > 0)) throw InputError("cues", "the audio has no duration");
  std::vector<MouthCue> cues;
  for (std::size_t k = 0; k < phones.size(); ++k) {
    const double start = std::clamp(phones[k].start, 0.0, duration), end = std::clamp(phones[k].end, 0.0, duration);
    if (end <= start) continue;
    char shape = phone_shape(phones[k].phone);
    // HH has no shape of its own: the mouth is already in the next phone's.
    if (phones[k].phone == "HH" && k + 1 < phones.size()) shape = phone_shape(phones[k + 1].phone);
    // Lip rounding anticipates: a plain consonant before a rounded vowel is rounded already.
    if (shape == 'B' && k + 1 < phones.size()) {
      const char next = phone_shape(phones[k + 1].phone);
      if (rounded(next)) shape = next;
    }
    cues.push_back({start, end, fallback(o, shape)});
  }
  return finished(cues, duration, o);
}

std::vector<MouthCue> cues_from_mouth(const std::vector<FrameLabel>& frames, const Eigen::MatrixXd& controls,
                                      double fps, double duration, const CueOptions& o) {
  o.validate();
  if (!(duration > 0)) throw InputError("cues", "the audio has no duration");
  if (controls.rows() != static_cast<Eigen::Index>(frames.size()) || controls.cols() < kRoundingColumn + 1)
    throw InputError("cues", "one row of mouth controls per frame is needed");
  std::vector<MouthCue> cues;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double open = controls(static_cast<Eigen::Index>(k), kOpeningColumn);
    const double round = controls(static_cast<Eigen::Index>(k), kRoundingColumn);
    const char table = phone_shape(frames[k].phone);
    char shape = table;
    if (table != 'X' && table != 'A' && table != 'G') {
      shape = shape_of_mouth(open, round, o);
      if (shape == 'C' && table == 'H') shape = 'H';
    }
    cues.push_back({static_cast<double>(k) / fps, std::min(static_cast<double>(k + 1) / fps, duration), fallback(o, shape)});
  }
  return finished(cues, duration, o);
}

char shape_of_mouth(double open, double round, const CueOptions& o) {
  if (round >= o.round_f && open < o.open_c) return 'F';
  if (round >= o.round_e && open < o.open_d) return 'E';
  if (open >= o.open_d) return 'D';
  if (open >= o.open_c) return 'C';
  return 'B';
}

int shape_openness(char shape) {
  switch (shape) {
    case 'B': return 1;
    case 'E': case 'F': case 'G': case 'H': return 2;
    case 'C': return 3;
    case 'D': return 4;
    default: return 0;
  }
}

}  // namespace talkhead
