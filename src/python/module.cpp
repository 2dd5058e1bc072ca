// Python bindings (pybind11): the library's main paths for Debian's /usr/bin/python3, built by
// `make build` into build/python/. Long calls release the GIL; every talkhead error becomes
// talkhead.Error (a RuntimeError) with the same "FILE: problem" message.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <malloc.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>

#include <talkhead/talkhead.hpp>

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

// JSON text of the library's reports as Python objects (one vocabulary with the CLI).
py::object from_json(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// One animated line as Python sees it: the animation and all 68 points per frame by the
// library's one rule (TalkingHeadModel::landmarks68: the AAM's points as synthesised, the
// others from the model's background frame at the frame's pose; NaN when it has none).
struct LineAnimation {
  Animation a;
  Eigen::MatrixXd landmarks68;  // frames x 136: x0, y0, x1, y1, ...
};

LineAnimation line_animation(const Animator& animator, Animation a) {
  LineAnimation out{std::move(a), {}};
  const Animation& x = out.a;
  out.landmarks68.resize(x.params.rows(), 136);
  for (Eigen::Index k = 0; k < x.params.rows(); ++k) {
    const Similarity& pose = x.poses.size() == static_cast<std::size_t>(x.params.rows()) ? x.poses[k] : x.poses.at(0);
    const Shape s = animator.model().landmarks68(x.params.row(k), pose);
    for (int p = 0; p < 68; ++p) {
      out.landmarks68(k, 2 * p) = s(p, 0);
      out.landmarks68(k, 2 * p + 1) = s(p, 1);
    }
  }
  return out;
}

py::array_t<double> landmarks_array(const LineAnimation& l) {
  const auto T = static_cast<py::ssize_t>(l.landmarks68.rows());
  py::array_t<double> out({T, py::ssize_t{68}, py::ssize_t{2}});
  auto v = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < T; ++k)
    for (py::ssize_t p = 0; p < 68; ++p) {
      v(k, p, 0) = l.landmarks68(k, 2 * p);
      v(k, p, 1) = l.landmarks68(k, 2 * p + 1);
    }
  return out;
}

// Training options from Python keywords, named as the CLI's flags (--dnn-hidden: dnn_hidden).
TrainOptions train_options_of(const py::dict& options) {
  TrainOptions o;
  for (auto [key, value] : options) {
    const std::string k = py::str(key);
    auto& net = o.methods.phone_network;  // the networks' shared settings (the CLI's --dnn-*)
    if (k == "max_frames") o.max_frames_per_state = value.cast<int>();
    else if (k == "train_iterations") o.sgpdm.optimise.max_iterations = value.cast<int>();
    else if (k == "texture_scale") o.aam.texture_scale = value.cast<double>();
    else if (k == "seed") o.seed = value.cast<std::uint64_t>();
    else if (k == "networks") o.methods.networks = value.cast<bool>();
    else if (k == "dnn_hidden") net.hidden = value.cast<int>();
    else if (k == "dnn_depth") net.depth = value.cast<int>();
    else if (k == "dnn_epochs") net.max_epochs = value.cast<int>();
    else if (k == "dnn_coefficients") o.methods.network_coefficients = value.cast<int>();
    else if (k == "phones_network") o.methods.phones_network_on = value.cast<bool>();
    else if (k == "stream_hidden") o.methods.stream_network.hidden = value.cast<int>();
    else if (k == "stream_depth") o.methods.stream_network.depth = value.cast<int>();
    else if (k == "sparse_sgpdm") o.methods.sparse_sgpdm_on = value.cast<bool>();
    else if (k == "dnn_voices") {  // as `train --dnn-voices`: "PITCH:FORMANTS" strings
      for (const auto& v : value.cast<std::vector<std::string>>()) {
        try {
          o.methods.voice_shifts.push_back(VoiceShift::parse(v));
        } catch (const InputError& e) {
          throw UsageError("train: dnn_voices: " + e.problem());
        }
      }
    }
    else if (k == "methods") {  // as `train --methods`: names or aliases
      for (const auto& name : value.cast<std::vector<std::string>>()) {
        const MethodType* t = find_method_type(name);
        if (!t) throw UsageError("train: methods: no method is called '" + name + "'; methods: " + method_type_list());
        o.methods.only.push_back(t->name);
      }
    }
    else throw UsageError("train: unknown option '" + k + "'");
  }
  return o;
}

using ModelPtr = std::shared_ptr<Animator>;

// A path (str or os.PathLike), or the bytes of a media file (copied: called with the GIL held),
// whose `name` stands for the file in errors and warnings.
MediaSource media_source(const py::object& media, const std::string& name) {
  if (py::isinstance<py::bytes>(media))
    return MediaSource::from_bytes(std::string(media.cast<py::bytes>()), name.empty() ? "<bytes>" : name);
  if (py::isinstance<py::bytearray>(media))
    return MediaSource::from_bytes(std::string(media.cast<py::bytearray>()), name.empty() ? "<bytes>" : name);
  return MediaSource(media.cast<std::filesystem::path>());
}

// A training as tasks, for an executor in Python (talkhead.distributed): the graph of
// pipeline/training.hpp for one request.
struct TrainingTasks {
  TrainRequest request;
  Cache cache;
  TaskGraph graph;
};

std::map<std::string, std::string> bytes_map(const py::dict& d) {
  std::map<std::string, std::string> out;
  for (auto [k, v] : d) out[py::str(k)] = std::string(v.cast<py::bytes>());
  return out;
}

// The files of a directory, by name (what a line's synthesis returns to the client).
py::dict files_of(const std::filesystem::path& dir) {
  py::dict out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    out[py::str(e.path().filename().string())] = py::bytes(bytes);
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_talkhead, m) {
  m.doc() = "talkhead: speech-driven facial animation (the SSGPDM-VLMM, baselines, sliding-window networks)";
  m.def("method_types", [] { return from_json(method_types_json()); },
        "Every method of the registry: name, aliases, summary, what it reads");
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

  py::class_<LineAnimation>(m, "Animation", "One animated line: parameters, landmarks, states")
      .def_property_readonly("method", [](const LineAnimation& l) { return l.a.method; })
      .def_property_readonly("chosen_by", [](const LineAnimation& l) { return l.a.chosen_by; })
      .def_property_readonly("voice_ratio", [](const LineAnimation& l) { return l.a.voice_ratio; },
                             "how far the voice lies from the speaker's (1: the speaker's own unseen speech; None: not judged)")
      .def_property_readonly("frequency_warp", [](const LineAnimation& l) { return l.a.frequency_warp; },
                             "the vocal-tract-length warp its phones were aligned with (1: none); None for "
                             "phones not aligned (recognised, or read from a .lab or .TextGrid)")
      .def_property_readonly("warnings", [](const LineAnimation& l) { return l.a.warnings; },
                             "what the media policy trimmed, each 'FILE: ...'")
      .def_property_readonly("params", [](const LineAnimation& l) { return l.a.params; },
                             "frames x P AAM parameters (face offset added)")
      .def_property_readonly("features", [](const LineAnimation& l) { return l.a.synthesis.features; },
                             "frames x P normalised visual features (the evaluation's units)")
      .def_property_readonly("landmarks", &landmarks_array,
                             "frames x 68 x 2 pixels: the AAM's points as synthesised, the others from the "
                             "model's background frame at the frame's pose (NaN when the model has none)")
      .def_property_readonly("states", [](const LineAnimation& l) { return l.a.synthesis.frame_state; },
                             "per frame: the VLMM state of its labels")
      .def_property_readonly("model_states", [](const LineAnimation& l) { return l.a.synthesis.model_state; },
                             "per frame: the state whose SGPDM was used, -1 for other methods")
      .def_property_readonly("phones", [](const LineAnimation& l) {
        std::vector<std::string> p;
        for (const auto& x : l.a.input.labels) p.push_back(x.phone);
        return p;
      })
      .def_property_readonly("score", [](const LineAnimation& l) -> py::object {
        if (!l.a.score) return py::none();
        py::dict d;
        d["mse"] = l.a.score->mse;
        d["cc"] = l.a.score->cc;
        d["lip_rmse_px"] = l.a.score->lip_rmse_px;
        // Against dlib's own points on the video (NaN where unknown): as eval --json's lips.
        const LipScore& lips = l.a.score->lips;
        d["lips"] = py::dict(py::arg("opening_cc") = lips.opening_cc, py::arg("opening_cc_speech") = lips.opening_cc_speech,
                             py::arg("width_cc") = lips.width_cc, py::arg("lmd_px") = lips.lmd_px);
        return d;
      });

  py::class_<Animator, ModelPtr>(m, "Model", "A trained talking head (a .thm file)")
      .def_static("load", [](const std::filesystem::path& p) { return std::make_shared<Animator>(Animator::load(p)); },
                  py::arg("path"), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("methods", &Animator::methods)
      .def_property_readonly("params", [](const Animator& a) { return a.model().aam().params(); })
      .def_property_readonly("states", [](const Animator& a) { return a.model().state_count(); })
      .def_property_readonly("built_with", [](const Animator& a) { return a.model().built_with(); },
                             "The versions of talkhead and its numerical libraries the model was trained with")
      .def_property_readonly("validation_scores",
                             [](const Animator& a) { return from_json(methods_json(a.model())["validation"]); })
      .def("save", [](const Animator& a, const std::filesystem::path& p) { a.model().save(p); }, py::arg("path"))
      .def(
          "animate",
          [](const Animator& a, const py::object& media_arg, std::optional<std::string> transcript,
             std::optional<std::string> align, bool recognize, const std::string& method, bool render,
             std::optional<std::filesystem::path> output, const std::string& name, bool strict_face) {
            const LabelSource source = label_source(transcript, align, recognize);
            const MediaSource media = media_source(media_arg, name);
            py::gil_scoped_release release;
            AnimateOptions o;
            o.method = method;
            o.render = render || output.has_value();
            o.strict_face = strict_face;
            Animation r = a.animate(media, source, o);
            if (output) a.write(r, media, *output);
            return line_animation(a, std::move(r));
          },
          py::arg("media"), py::kw_only(), py::arg("transcript") = py::none(), py::arg("align") = py::none(),
          py::arg("recognize") = false, py::arg("method") = "", py::arg("render") = false,
          py::arg("output") = py::none(), py::arg("name") = "", py::arg("strict_face") = false,
          "Animates speech: media is a path or the bytes of a media file (name= stands for it in errors). "
          "Labels: transcript= (forced alignment), align= (a label file), or neither "
          "(phone recognition). method='' uses the model's best for those labels. strict_face=True refuses "
          "a video whose face does not look like the model's speaker (else a warning). output= writes "
          "params.csv, landmarks.csv and video.mp4 (and comparisons for a video) into that directory.");

  m.def(
      "mfcc",
      [](const py::object& media_arg, const std::string& name) {
        const MediaSource media = media_source(media_arg, name);
        py::gil_scoped_release release;
        return Eigen::MatrixXd(mfcc_of_media(media, Mfcc(MfccOptions{})));
      },
      py::arg("media"), py::kw_only(), py::arg("name") = "",
      "MFCC, one row per 25 Hz video frame (20 coefficients); media is a path or a media file's bytes");

  m.def(
      "label",
      [](const py::object& media_arg, std::optional<std::string> transcript, std::optional<std::string> align,
         bool recognize, const std::string& name) {
        const LabelSource source = label_source(transcript, align, recognize);
        const MediaSource media = media_source(media_arg, name);
        py::gil_scoped_release release;
        Labeler labeler;
        std::vector<std::tuple<double, double, std::string, std::string>> out;
        for (const auto& p : labeler.label(decode_audio(media, 16000), source, media.name()))
          out.emplace_back(p.start, p.end, p.phone, p.word);
        return out;
      },
      py::arg("media"), py::kw_only(), py::arg("transcript") = py::none(), py::arg("align") = py::none(),
      py::arg("recognize") = false, py::arg("name") = "",
      "Phone segments (start s, end s, phone, word); media is a path or a media file's bytes");

  m.def(
      "train_options",
      [](py::dict options) {
        TrainRequest request;
        request.options = train_options_of(options);
        return from_json(train_options_json(resolved_train_options(request)));
      },
      py::arg("options") = py::dict(),
      "The options train() would run with (what `talkhead train --print-options` prints for the same flags)");

  m.def(
      "train",
      [](std::optional<std::filesystem::path> corpus, const std::filesystem::path& split,
         const std::filesystem::path& validation, std::optional<std::string> cache, py::dict options, bool hold_out,
         std::vector<std::filesystem::path> files, std::vector<std::filesystem::path> transcripts) {
        TrainRequest request;
        if (corpus.has_value() == !files.empty())
          throw std::invalid_argument("train: give a corpus directory or files=[...] (media files), not both");
        request.corpus = corpus.value_or(std::filesystem::path());
        request.files = std::move(files);
        request.transcripts = std::move(transcripts);
        request.split = split;
        request.validation = validation;
        request.hold_out = hold_out;
        request.options = train_options_of(options);
        py::gil_scoped_release release;
        return std::make_shared<Animator>(train_from_corpus(request, cache_of(cache)));
      },
      py::arg("corpus") = py::none(), py::kw_only(), py::arg("split") = py::str(""),
      py::arg("validation") = py::str(""), py::arg("cache") = py::none(), py::arg("options") = py::dict(),
      py::arg("hold_out") = true, py::arg("files") = std::vector<std::filesystem::path>(),
      py::arg("transcripts") = std::vector<std::filesystem::path>(),
      "Trains a model on a corpus split, or on media files (takes, with one transcript file each or their labels "
      "beside them), as `talkhead train` does (without validation=, a share of the training "
      "sentences held out unless hold_out=False; options, named as its flags: max_frames, "
      "train_iterations, texture_scale, seed, networks, dnn_hidden, dnn_depth, dnn_epochs, dnn_coefficients, phones_network, dnn_voices "
      "(a list of 'PITCH:FORMANTS' strings), stream_hidden, stream_depth, sparse_sgpdm)");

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
        return from_json(evaluation_json(e, recognize ? LabelOrigin::recognised : LabelOrigin::aligned));
      },
      py::arg("model"), py::arg("corpus"), py::kw_only(), py::arg("split") = py::str(""),
      py::arg("methods") = std::vector<std::string>{}, py::arg("recognize") = false, py::arg("cache") = py::none(),
      "AMSE and ACC (Table 1) of the model's methods on a corpus split, as a dict");

  // Dask starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes glibc's mmap
  // threshold at 128 KiB: every larger Eigen temporary is mapped and unmapped anew, and the
  // heap's top is given back after almost every free (measured: the embedded corpus's training
  // tasks took 42 s in such a process against 24 s). Thresholds of 32 and 64 MiB end the churn
  // and still give memory back in large pieces.
  m.def("_tune_allocator_for_workers", [] {
        mallopt(M_MMAP_THRESHOLD, 32 << 20);
        mallopt(M_TRIM_THRESHOLD, 64 << 20);
      },
        "Raises glibc's mmap and trim thresholds to 32 and 64 MiB in this process (talkhead.distributed's workers)");
  m.def("versions", [] { return library_versions(); },
        "The versions of talkhead and of the libraries that shape its numbers (a worker whose versions "
        "differ would compute other bytes)");

  py::class_<TrainingTasks, std::shared_ptr<TrainingTasks>>(
      m, "TrainingGraph",
      "A training as tasks (what `talkhead train` runs on one machine), for another executor: each task "
      "reads its inputs' bytes and returns bytes; model() makes the model of every task's result")
      .def(py::init([](const std::filesystem::path& corpus, const std::filesystem::path& split,
                       const std::filesystem::path& validation, std::optional<std::string> cache, py::dict options,
                       bool skip_bad, bool hold_out) {
             auto t = std::make_shared<TrainingTasks>();
             t->request.corpus = corpus;
             t->request.split = split;
             t->request.validation = validation;
             t->request.hold_out = hold_out;
             t->request.options = train_options_of(options);
             t->request.skip_bad = skip_bad;
             t->cache = cache_of(cache);
             t->graph = training_graph(t->request, t->cache);
             return t;
           }),
           py::arg("corpus"), py::kw_only(), py::arg("split") = py::str(""),
           py::arg("validation") = py::str(""), py::arg("cache") = py::none(),
           py::arg("options") = py::dict(), py::arg("skip_bad") = false, py::arg("hold_out") = true)
      .def_property_readonly("tasks",
                             [](const TrainingTasks& t) {
                               std::vector<std::tuple<std::string, std::vector<std::string>, bool>> out;
                               for (const auto& task : t.graph.tasks()) out.emplace_back(task.id, task.inputs, task.wide);
                               return out;
                             },
                             "(id, input ids, wide) of every task, each after its inputs")
      .def(
          "run",
          [](const TrainingTasks& t, const std::string& id, const py::dict& inputs) {
            const auto in = bytes_map(inputs);
            std::string out;
            {
              py::gil_scoped_release release;
              out = t.graph.run(id, in);
            }
            return py::bytes(out);
          },
          py::arg("id"), py::arg("inputs"), "Runs one task given its inputs' results by id; returns its result")
      .def(
          "skipped", [](const TrainingTasks&, const std::string& id, const py::bytes& result) {
            return skipped_by(id, std::string(result));
          },
          py::arg("id"), py::arg("result"), "The sentences a front-end task left out ('FILE: problem' each)")
      .def(
          "model",
          [](const TrainingTasks&, const py::dict& results) {
            const auto r = bytes_map(results);
            py::gil_scoped_release release;
            return std::make_shared<Animator>(trained_model_of(r));
          },
          py::arg("results"), "The trained model of every task's result by id (what `talkhead train` writes)");

  m.def(
      "evaluate_shard",
      [](const ModelPtr& model, const std::filesystem::path& corpus, const std::filesystem::path& split,
         const std::string& shard, std::vector<std::string> methods, bool recognize, std::optional<std::string> cache) {
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          const Shard part = shard.empty() ? Shard{} : Shard::parse(shard);
          const Cache c = cache_of(cache);
          const PreparedSplit data = prepare_split(corpus, split, {}, c, false, recognize, part);
          SynthesisOptions o;
          o.smoothness = true;  // as eval without --no-smoothness
          j = evaluate_split_json({&model->model()}, data, methods, o, c,
                                  recognize ? LabelOrigin::recognised : LabelOrigin::aligned, corpus.string(),
                                  split.string(), part);
        }
        return from_json(j);
      },
      py::arg("model"), py::arg("corpus"), py::kw_only(), py::arg("split") = py::str(""),
      py::arg("shard") = "", py::arg("methods") = std::vector<std::string>{}, py::arg("recognize") = false,
      py::arg("cache") = py::none(),
      "What `talkhead eval --json --shard I/N` prints: one shard's evaluation with per-sentence scores");

  m.def(
      "merge_evaluations",
      [](const std::vector<std::pair<std::string, std::string>>& files) {
        std::vector<std::pair<std::string, nlohmann::json>> parsed;
        for (const auto& [name, text] : files) {
          auto j = nlohmann::json::parse(text, nullptr, false);
          if (j.is_discarded()) throw InputError(name, "is not JSON");
          parsed.emplace_back(name, std::move(j));
        }
        const MergedEvaluation e = merge_evaluations(parsed);
        return from_json(evaluation_json(e.evaluation, e.labels, e.names, e.positions));
      },
      py::arg("files"),
      "What `talkhead eval --merge --json` prints for (name, JSON text) of each shard's evaluation");

  m.def("batch_lines", [](const std::filesystem::path& list) {
        std::vector<std::pair<std::string, std::string>> lines;
        for (const auto& l : read_batch(list)) lines.emplace_back(l.name, l.media.string());
        return lines;
      }, py::arg("list"), "(output name, media path) of each line of a batch list (synth --batch LIST), in order");

  m.def(
      "synthesize_batch_line",
      [](const ModelPtr& model, const std::filesystem::path& list, std::size_t index, const std::filesystem::path& work,
         const std::filesystem::path& output, const std::string& method) {
        nlohmann::json summary;
        {
          py::gil_scoped_release release;
          const auto lines = read_batch(list);
          if (index >= lines.size()) throw InputError(list.string(), "has no line " + std::to_string(index + 1));
          const BatchLine& line = lines[index];
          SynthRequest request;
          request.method = method;
          request.synthesis.smoothness = true;  // as synth without --no-smoothness
          DirectorySynthesis d = synthesize_to_directory(*model, line.media, line.labels, request, work);
          // The summary names the files where the client puts them.
          d.video = output / d.video.filename();
          for (auto& p : d.exports) p = output / p.filename();
          summary = synthesis_json(d, output);
        }
        return py::make_tuple(from_json(summary), files_of(work));
      },
      py::arg("model"), py::arg("list"), py::arg("index"), py::kw_only(), py::arg("work"), py::arg("output"),
      py::arg("method") = "",
      "Line `index` of a batch list synthesised as `synth --batch` does into the directory `work`; returns "
      "(its summary, naming the files under `output`, and {file name: bytes} of what it wrote)");
}
