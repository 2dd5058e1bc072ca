// The 15 visemes of Meta's OVRLipSync (sil PP FF TH DD kk CH SS nn RR aa E I O U), the set
// 3-D avatar players take (Ready Player Me avatars, browser players such as TalkingHead):
// timed viseme cues from phones, and per-frame viseme weights.
//
// Contract: viseme_of_phone() maps every phone of phone_set() (HH has no viseme of its own:
// -1, the caller takes the next phone's); viseme_cues() covers [0, duration] without gaps,
// neighbouring cues differ; viseme_weights() rows sum to 1.
#pragma once
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "phonetics/phone_alignment.hpp"

namespace talkhead {

constexpr int kOvrVisemes = 15;
// Their names, in OVRLipSync's order (index = viseme id; 0 = sil).
const std::array<const char*, kOvrVisemes>& ovr_viseme_names();

// The viseme of an ARPAbet phone (or SIL): P B M -> PP, F V -> FF, TH DH -> TH, T D -> DD,
// K G NG -> kk, CH JH SH ZH -> CH, S Z -> SS, N L -> nn, R ER -> RR, AA AE AH AW AY -> aa,
// EH EY -> E, IH IY Y -> I, AO OW OY -> O, UH UW W -> U; HH -> -1.
int viseme_of_phone(const std::string& phone);

struct VisemeCue {
  double start = 0, end = 0;  // seconds
  int viseme = 0;
};

// Phones to visemes (HH takes the next phone's), gaps and the tail as sil, neighbours of one
// viseme joined. InputError("cues", ...) for a non-positive duration.
std::vector<VisemeCue> viseme_cues(const PhoneAlignment& phones, double duration);

// Frames x kOvrVisemes: the share of each frame's 40 ms each viseme covers, blended with the
// neighbouring frames (weights 1/4, 1/2, 1/4) so that the mouth moves into a viseme before it
// is heard, as speech does.
Eigen::MatrixXd viseme_weights(const std::vector<VisemeCue>& cues, std::size_t frames, double fps);

}  // namespace talkhead
