#include "face/landmarks.hpp"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace talkhead {
namespace {

dlib::array2d<unsigned char> to_gray(const RgbImage& image) {
  dlib::array2d<unsigned char> gray(image.height, image.width);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const auto* p = image.pixel(x, y);
      gray[y][x] = static_cast<unsigned char>((299 * p[0] + 587 * p[1] + 114 * p[2] + 500) / 1000);
    }
  return gray;
}

Shape to_shape(const dlib::full_object_detection& d) {
  Shape s(d.num_parts(), 2);
  for (unsigned i = 0; i < d.num_parts(); ++i) s.row(i) << d.part(i).x(), d.part(i).y();
  return s;
}

// The predictor model is 95 MB: loaded once per path and shared (prediction is thread-safe).
std::shared_ptr<const dlib::shape_predictor> load_predictor(const std::filesystem::path& path) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, std::shared_ptr<const dlib::shape_predictor>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[path];
  if (!slot) {
    if (!std::filesystem::exists(path))
      throw InputError(path.string(), "dlib 68-point shape predictor not found (install libdlib-data, or set "
                                      "TALKHEAD_DLIB_MODEL)");
    auto sp = std::make_shared<dlib::shape_predictor>();
    try {
      dlib::deserialize(path.string()) >> *sp;
    } catch (const std::exception&) {
      throw InputError(path.string(), "not a dlib shape predictor model");
    }
    if (sp->num_parts() != 68) throw InputError(path.string(), "shape predictor does not give 68 points");
    slot = sp;
  }
  return slot;
}

std::vector<int> range(int a, int b) {
  std::vector<int> v;
  for (int i = a; i <= b; ++i) v.push_back(i);
  return v;
}

}  // namespace

PointSet PointSet::lower_face() {
  PointSet p;
  for (auto r : {range(0, 16), range(27, 35), range(48, 67)}) p.indices.insert(p.indices.end(), r.begin(), r.end());
  return p;
}

PointSet PointSet::all68() { return PointSet{range(0, 67)}; }

PointSet PointSet::parse(const std::string& spec) {
  if (spec == "lower-face") return lower_face();
  if (spec == "all") return all68();
  std::vector<bool> on(68, false);
  for (const auto& part : split(spec, ',')) {
    auto dash = part.find('-');
    auto bad = [&] { return UsageError("point set '" + spec + "': expected indices 0-67 such as 0-16,48-67"); };
    auto a = parse_int(part.substr(0, dash));
    auto b = dash == std::string::npos ? a : parse_int(part.substr(dash + 1));
    if (!a || !b || *a < 0 || *b > 67 || *a > *b) throw bad();
    for (long long i = *a; i <= *b; ++i) on[i] = true;
  }
  PointSet p;
  for (int i = 0; i < 68; ++i)
    if (on[i]) p.indices.push_back(i);
  if (p.indices.size() < 3) throw UsageError("point set '" + spec + "' has fewer than 3 points");
  return p;
}

Shape PointSet::select(const Shape& landmarks68) const {
  Shape s(indices.size(), 2);
  for (std::size_t i = 0; i < indices.size(); ++i) s.row(i) = landmarks68.row(indices[i]);
  return s;
}

struct LandmarkDetector::Impl {
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  std::shared_ptr<const dlib::shape_predictor> predictor;
};

LandmarkDetector::LandmarkDetector(const std::filesystem::path& model) : impl_(std::make_unique<Impl>()) {
  impl_->predictor = load_predictor(model.empty() ? default_model() : model);
}
LandmarkDetector::~LandmarkDetector() = default;
LandmarkDetector::LandmarkDetector(LandmarkDetector&&) noexcept = default;

std::filesystem::path LandmarkDetector::default_model() {
  if (const char* env = std::getenv("TALKHEAD_DLIB_MODEL"); env && *env) return env;
  return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

std::optional<Shape> LandmarkDetector::detect(const RgbImage& image) {
  auto gray = to_gray(image);
  auto faces = impl_->detector(gray);
  if (faces.empty()) return std::nullopt;
  auto largest = *std::max_element(faces.begin(), faces.end(),
                                   [](const auto& a, const auto& b) { return a.area() < b.area(); });
  return to_shape((*impl_->predictor)(gray, largest));
}

Shape LandmarkDetector::track(const RgbImage& image, const Shape& previous) const {
  auto gray = to_gray(image);
  // dlib's detector boxes are roughly the square from brows to chin, centred on the 68 points'
  // bounding box; rebuild such a box from the previous points.
  Eigen::Vector2d lo = previous.colwise().minCoeff(), hi = previous.colwise().maxCoeff();
  Eigen::Vector2d centre = 0.5 * (lo + hi);
  double side = 0.5 * ((hi - lo).maxCoeff() + (hi - lo).minCoeff()) * 1.05;
  dlib::rectangle box(std::lround(centre.x() - side / 2), std::lround(centre.y() - side / 2),
                      std::lround(centre.x() + side / 2), std::lround(centre.y() + side / 2));
  return to_shape((*impl_->predictor)(gray, box));
}

Shape read_pts(const std::filesystem::path& path) {
  const std::string origin = path.string();
  std::vector<std::string> lines;
  for (auto& l : lines_of(read_file(path))) {
    auto t = trim(l);
    if (!t.empty()) lines.push_back(t);
  }
  auto bad = [&](const std::string& what) { return InputError(origin, what); };
  if (lines.size() < 4 || !lines[0].starts_with("version:")) throw bad("not a .pts file (no 'version:' line)");
  if (!lines[1].starts_with("n_points:")) throw bad("no 'n_points:' line");
  auto count = parse_int(trim(lines[1].substr(9)));
  if (!count || *count < 1 || *count > 100000) throw bad("n_points must be a number between 1 and 100000");
  const int n = static_cast<int>(*count);
  if (lines[2] != "{") throw bad("expected '{' after n_points");
  if (static_cast<int>(lines.size()) < n + 4 || lines[n + 3] != "}")
    throw bad("expected " + std::to_string(n) + " points and a closing '}'");
  Shape s(n, 2);
  for (int i = 0; i < n; ++i) {
    auto f = split_ws(lines[3 + i]);
    if (f.size() != 2) throw bad("point " + std::to_string(i + 1) + " is not 'x y'");
    auto x = parse_double(f[0]), y = parse_double(f[1]);
    if (!x || !y) throw bad("point " + std::to_string(i + 1) + " has a non-numeric or non-finite coordinate");
    s(i, 0) = *x;
    s(i, 1) = *y;
  }
  return s;
}

void write_pts(const std::filesystem::path& path, const Shape& shape) {
  std::ostringstream out;
  out.precision(10);
  out << "version: 1\nn_points: " << shape.rows() << "\n{\n";
  for (Eigen::Index i = 0; i < shape.rows(); ++i) out << shape(i, 0) << ' ' << shape(i, 1) << '\n';
  out << "}\n";
  write_file_atomic(path, out.str());
}

}  // namespace talkhead
