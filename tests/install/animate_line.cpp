// An external program using only the installed public header: trains a small model on a few
// sentences of the installed embedded corpus, animates one line by every method it holds,
// and prints one line per method: NAME FRAMES FIRST_PARAM. Exit 1 on any error.
#include <talkhead/talkhead.hpp>

#include <cstdio>
#include <exception>
#include <fstream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: animate_line CORPUS WORKDIR\n");
    return 2;
  }
  try {
    const std::filesystem::path corpus = argv[1], work = argv[2];
    std::filesystem::create_directories(work);
    std::ifstream names(corpus / "splits" / "train.txt");
    std::ofstream split(work / "train.txt");
    std::string name;
    for (int k = 0; k < 6 && names >> name; ++k) split << name << "\n";
    split.close();

    talkhead::TrainRequest request;
    request.corpus = corpus;
    request.split = work / "train.txt";
    request.options.max_frames_per_state = 20;
    request.options.sgpdm.optimise.max_iterations = 10;
    request.options.aam.texture_scale = 0.25;
    request.options.prototypes.per_phone = 2;
    request.options.methods.networks = false;
    const talkhead::Animator animator(talkhead::train_from_corpus(request, talkhead::Cache()));

    const auto words = talkhead::LabelSource::from_file(corpus / "align" / "sbbn6n.align");  // a test sentence
    for (const auto& method : animator.methods()) {
      talkhead::AnimateOptions options;
      options.method = method;
      options.render = false;
      const talkhead::Animation a = animator.animate(corpus / "video" / "sbbn6n.mpg", words, options);
      std::printf("%s %lld %.6f\n", a.method.c_str(), static_cast<long long>(a.params.rows()), a.params(0, 0));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animate_line: %s\n", e.what());
    return 1;
  }
}
