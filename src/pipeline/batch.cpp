#include "pipeline/batch.hpp"

#include <exception>
#include <new>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "core/text.hpp"

namespace talkhead {
namespace {

// The best label file beside the media: phones as they are first, then word timings.
LabelSource beside(const std::filesystem::path& media) {
  for (const char* ext : {".lab", ".TextGrid", ".align"}) {
    auto p = media;
    p.replace_extension(ext);
    if (std::filesystem::is_regular_file(p)) return LabelSource::from_file(p);
  }
  return {};
}

}  // namespace

std::vector<BatchLine> read_batch(const std::filesystem::path& list) {
  std::ifstream in(list, std::ios::binary);
  if (!in) throw InputError(list.string(), "cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  if (!is_valid_utf8(text.str())) throw InputError(list.string(), "is not UTF-8 text");
  const auto base = list.parent_path();
  std::vector<BatchLine> out;
  std::set<std::string> names;
  int number = 0;
  for (const auto& raw : lines_of(text.str())) {
    ++number;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const auto tab = raw.find('\t');
    const std::string media = trim(raw.substr(0, tab));
    const std::string transcript = tab == std::string::npos ? "" : trim(raw.substr(tab + 1));
    const std::string where = "line " + std::to_string(number);
    if (media.empty()) throw InputError(list.string(), where + ": no media file before the tab");
    BatchLine b;
    b.media = std::filesystem::path(media).is_absolute() ? std::filesystem::path(media) : base / media;
    b.name = b.media.stem().string();
    b.labels = transcript.empty() ? beside(b.media) : LabelSource{LabelSource::Kind::transcript, transcript};
    if (!names.insert(b.name).second)
      throw InputError(list.string(), where + ": a second line for the output name '" + b.name + "'");
    out.push_back(std::move(b));
  }
  if (out.empty()) throw InputError(list.string(), "no lines");
  return out;
}

std::vector<BatchLine> lines_of_shard(std::vector<BatchLine> lines, const Shard& shard) {
  std::erase_if(lines, [&](const BatchLine& l) { return !shard.holds(l.name); });
  return lines;
}

std::vector<std::string> run_batch(const std::vector<BatchLine>& lines,
                                   const std::function<void(const BatchLine&)>& work) {
  std::vector<std::string> errors(lines.size());
  std::vector<std::exception_ptr> fatal(lines.size());
  SerialBlas serial;  // the lines own the cores; one guard for all (the guards are global)
#pragma omp parallel for schedule(dynamic)
  for (std::size_t i = 0; i < lines.size(); ++i) {
    try {
      work(lines[i]);
    } catch (const InputError& e) {
      errors[i] = e.what();
    } catch (const std::bad_alloc&) {  // this line was too much: the others go on
      errors[i] = item_error(lines[i].media.string(), "animating it").what();
    } catch (...) {  // a bug or a stop: nothing may leave the parallel region, it ends the batch after
      fatal[i] = std::current_exception();
    }
  }
  for (const auto& f : fatal)
    if (f) std::rethrow_exception(f);
  return errors;
}

}  // namespace talkhead
