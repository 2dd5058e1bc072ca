#include "pipeline/directory_synthesis.hpp"

#include "core/error.hpp"
#include "methods/registry.hpp"

namespace talkhead {

DirectorySynthesis synthesize_to_directory(const Animator& animator, const MediaSource& media,
                                           const LabelSource& labels, const SynthRequest& request,
                                           const std::filesystem::path& out) {
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out))
    throw InputError(out.string(), "exists and is not a directory");
  AnimateOptions options;
  options.method = request.method;
  options.synthesis = request.synthesis;
  options.frontend = request.frontend;
  options.strict_face = request.strict_face;
  options.choose_frequency_warp = request.choose_frequency_warp;
  options.progress = request.progress;
  options.render = false;  // write() draws the video as it encodes it: memory bounded by a batch
  DirectorySynthesis d;
  if (request.exports.names.empty()) {
    d.summary = animator.animate_to(media, labels, options, out);  // speech of any length in bounded memory
  } else {  // the exports are made of the whole animation
    const Animation a = animator.animate(media, labels, options);
    d.summary = summary_of(a, animator.write(a, media, out));
    const LipSync sync = lip_sync_of_animation(a, animator.model(), animator.mouth_range(), request.exports.cues);
    d.exports = write_exports(sync, request.exports, media, out);
  }
  d.video = out / "video.mp4";
  d.warnings = d.summary.warnings;  // the media policy's, already logged
  if (d.summary.unseen_phone_frames) {
    const MethodType* t = find_method_type(d.summary.method);
    d.warnings.push_back(media.name() + ": " + std::to_string(d.summary.unseen_phone_frames) +
                         " frames have phones the model never saw" +
                         (t && t->state_models ? "; they use the start state's model" : ""));
  }
  return d;
}

}  // namespace talkhead
