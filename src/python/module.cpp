// Python bindings (pybind11): the library's main paths for Debian's /usr/bin/python3, built by
// `make build` into build/python/. Long calls release the GIL; every talkhead error becomes
// talkhead.Error (a RuntimeError) with the same "FILE: problem" message.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <limits>
#include <memory>

#include "audio/features.hpp"
#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "phonetics/labeler.hpp"
#include "pipeline/animator.hpp"
#include "pipeline/prepared_split.hpp"
#include "pipeline/training.hpp"

namespace py = pybind11;
using namespace talkhead;

namespace {

// At most one label source; none: phone recognition.
LabelSource label_source(const std::optional<std::string>& transcript, const std::optional<std::string>& align,
                         bool recognize) {
  if ((transcript.has_value() + align.has_value() + recognize) > 1)
    throw UsageError("give at most one of transcript=, align=, recognize=True");
  if (transcript) return {LabelSource::Kind::transcript, *transcript};
  if (align) return LabelSource::from_file(*align);
  return {LabelSource::Kind::recognize, ""};
}

Cache cache_of(const std::optional<std::string>& dir) {
  if (!dir) return Cache(Cache::default_dir());
  return dir->empty() ? Cache() : Cache(*dir);
}

// frames x 68 x 2 in the video's pixels; NaN for the points the model does not hold.
py::array_t<double> landmarks68(const Animation& a) {
  const auto T = static_cast<py::ssize_t>(a.landmarks.rows());
  py::array_t<double> out({T, py::ssize_t{68}, py::ssize_t{2}});
  auto v = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < T; ++k)
    for (py::ssize_t p = 0; p < 68; ++p) v(k, p, 0) = v(k, p, 1) = std::numeric_limits<double>::quiet_NaN();
  for (py::ssize_t k = 0; k < T; ++k)
    for (std::size_t i = 0; i < a.landmark_ids.size(); ++i) {
      const int p = a.landmark_ids[i];
      if (p < 0 || p >= 68) continue;
      v(k, p, 0) = a.landmarks(k, 2 * i);
      v(k, p, 1) = a.landmarks(k, 2 * i + 1);
    }
  return out;
}

py::dict evaluation_dict(const Evaluation& e) {
  py::dict d;
  d["sentences"] = e.sentences;
  py::list methods;
  for (const auto& m : e.methods) {
    py::dict x;
    x["name"] = m.name;
    x["amse"] = m.amse;
    x["amse_sd"] = m.amse_sd;
    x["acc"] = m.acc;
    x["acc_sd"] = m.acc_sd;
    x["nmse"] = m.nmse;
    x["lip_rmse_px"] = m.lip_rmse_px;
    x["acc_speech"] = m.acc_speech;
    x["acc_silence"] = m.acc_silence;
    x["acc_by_param"] = m.acc_by_param;
    methods.append(x);
  }
  d["methods"] = methods;
  return d;
}

using ModelPtr = std::shared_ptr<Animator>;

}  // namespace

PYBIND11_MODULE(talkhead, m) {
  m.doc() = "talkhead: speech-driven facial animation (SSGPDM-VLMM, baselines, sliding-window networks)";
  static py::exception<std::runtime_error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const InputError& e) {
      error(e.what());
    } catch (const Cancelled& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });

  py::class_<Animation>(m, "Animation", "One animated line: parameters, landmarks, states")
      .def_readonly("method", &Animation::method)
      .def_readonly("chosen_by", &Animation::chosen_by)
      .def_property_readonly("params", [](const Animation& a) { return a.params; },
                             "frames x P AAM parameters (face offset added)")
      .def_property_readonly("features", [](const Animation& a) { return a.synthesis.features; },
                             "frames x P normalised visual features (the evaluation's units)")
      .def_property_readonly("landmarks", &landmarks68, "frames x 68 x 2 pixels; NaN where the model has no point")
      .def_property_readonly("states", [](const Animation& a) { return a.synthesis.frame_state; },
                             "per frame: the VLMM state of its labels")
      .def_property_readonly("model_states", [](const Animation& a) { return a.synthesis.model_state; },
                             "per frame: the state whose SGPDM was used, -1 for other methods")
      .def_property_readonly("phones", [](const Animation& a) {
        std::vector<std::string> p;
        for (const auto& l : a.input.labels) p.push_back(l.phone);
        return p;
      })
      .def_property_readonly("score", [](const Animation& a) -> py::object {
        if (!a.score) return py::none();
        py::dict d;
        d["mse"] = a.score->mse;
        d["cc"] = a.score->cc;
        d["lip_rmse_px"] = a.score->lip_rmse_px;
        return d;
      });

  py::class_<Animator, ModelPtr>(m, "Model", "A trained talking head (a .thm file)")
      .def_static("load", [](const std::filesystem::path& p) { return std::make_shared<Animator>(Animator::load(p)); },
                  py::arg("path"), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("methods", &Animator::methods)
      .def_property_readonly("params", [](const Animator& a) { return a.model().aam().params(); })
      .def_property_readonly("states", [](const Animator& a) { return a.model().state_count(); })
      .def_property_readonly("validation_scores", [](const Animator& a) {
        py::list out;
        for (const auto& s : a.model().method_scores()) {
          py::dict d;
          d["method"] = s.method;
          d["labels"] = to_string(s.labels);
          d["acc"] = s.acc;
          d["amse"] = s.amse;
          d["sentences"] = s.sentences;
          out.append(d);
        }
        return out;
      })
      .def("save", [](const Animator& a, const std::filesystem::path& p) { a.model().save(p); }, py::arg("path"))
      .def(
          "animate",
          [](const Animator& a, const std::filesystem::path& media, std::optional<std::string> transcript,
             std::optional<std::string> align, bool recognize, const std::string& method, bool render,
             std::optional<std::filesystem::path> output) {
            const LabelSource source = label_source(transcript, align, recognize);
            py::gil_scoped_release release;
            AnimateOptions o;
            o.method = method;
            o.render = render || output.has_value();
            Animation r = a.animate(media, source, o);
            if (output) a.write(r, media, *output);
            return r;
          },
          py::arg("media"), py::kw_only(), py::arg("transcript") = py::none(), py::arg("align") = py::none(),
          py::arg("recognize") = false, py::arg("method") = "", py::arg("render") = false,
          py::arg("output") = py::none(),
          "Animates speech. Labels: transcript= (forced alignment), align= (a label file), or neither "
          "(phone recognition). method='' uses the model's best for those labels. output= writes "
          "params.csv, landmarks.csv and video.mp4 (and comparisons for a video) into that directory.");

  m.def(
      "mfcc",
      [](const std::filesystem::path& media) {
        py::gil_scoped_release release;
        return Eigen::MatrixXd(mfcc_of_media(media, Mfcc(MfccOptions{})));
      },
      py::arg("media"), "MFCC, one row per 25 Hz video frame (20 coefficients)");

  m.def(
      "label",
      [](const std::filesystem::path& media, std::optional<std::string> transcript, std::optional<std::string> align,
         bool recognize) {
        const LabelSource source = label_source(transcript, align, recognize);
        py::gil_scoped_release release;
        Labeler labeler;
        std::vector<std::tuple<double, double, std::string, std::string>> out;
        for (const auto& p : labeler.label(decode_audio(media, 16000), source, media.string()))
          out.emplace_back(p.start, p.end, p.phone, p.word);
        return out;
      },
      py::arg("media"), py::kw_only(), py::arg("transcript") = py::none(), py::arg("align") = py::none(),
      py::arg("recognize") = false, "Phone segments (start s, end s, phone, word)");

  m.def(
      "train",
      [](const std::filesystem::path& corpus, const std::filesystem::path& split,
         const std::filesystem::path& validation, std::optional<std::string> cache, py::dict options) {
        TrainOptions o;
        for (auto [key, value] : options) {
          const std::string k = py::str(key);
          if (k == "max_frames") o.max_frames_per_state = value.cast<int>();
          else if (k == "train_iterations") o.sgpdm.optimise.max_iterations = value.cast<int>();
          else if (k == "texture_scale") o.aam.texture_scale = value.cast<double>();
          else if (k == "seed") o.seed = value.cast<std::uint64_t>();
          else if (k == "networks") o.baselines.networks = value.cast<bool>();
          else if (k == "dnn_hidden")
            o.baselines.phone_network.hidden = o.baselines.audio_network.hidden = o.baselines.stream_network.hidden =
                value.cast<int>();
          else if (k == "dnn_depth")
            o.baselines.phone_network.depth = o.baselines.audio_network.depth = o.baselines.stream_network.depth =
                value.cast<int>();
          else if (k == "dnn_epochs")
            o.baselines.phone_network.max_epochs = o.baselines.audio_network.max_epochs =
                o.baselines.stream_network.max_epochs = value.cast<int>();
          else throw UsageError("train: unknown option '" + k + "'");
        }
        o.baselines.phone_network.seed = o.baselines.audio_network.seed = o.baselines.stream_network.seed = o.seed;
        py::gil_scoped_release release;
        o.validate();
        const Cache c = cache_of(cache);
        const PreparedSplit data = prepare_split(corpus, split, {}, c);
        PreparedSplit val, rec;
        if (!validation.empty()) {
          val = prepare_split(corpus, validation, {}, c);
          rec = prepare_split(corpus, validation, {}, c, false, true);
        }
        return std::make_shared<Animator>(train_model(data, o, c, nullptr, val, rec));
      },
      py::arg("corpus"), py::kw_only(), py::arg("split") = std::filesystem::path(),
      py::arg("validation") = std::filesystem::path(), py::arg("cache") = py::none(), py::arg("options") = py::dict(),
      "Trains a model on a corpus split (options: max_frames, train_iterations, texture_scale, seed, networks, "
      "dnn_hidden, dnn_depth, dnn_epochs)");

  m.def(
      "evaluate",
      [](const ModelPtr& model, const std::filesystem::path& corpus, const std::filesystem::path& split,
         std::vector<std::string> methods, bool recognize, std::optional<std::string> cache) {
        Evaluation e;
        {
          py::gil_scoped_release release;
          const Cache c = cache_of(cache);
          const PreparedSplit test = prepare_split(corpus, split, {}, c, false, recognize);
          e = evaluate({&model->model()}, test.sentences, test.media, methods, {}, c);
        }
        return evaluation_dict(e);
      },
      py::arg("model"), py::arg("corpus"), py::kw_only(), py::arg("split") = std::filesystem::path(),
      py::arg("methods") = std::vector<std::string>{}, py::arg("recognize") = false, py::arg("cache") = py::none(),
      "AMSE and ACC (Table 1) of the model's methods on a corpus split, as a dict");
}
