// The VLMM states' SGPDMs of a talking-head model, read from the model file on first use.
//
// Why: they are four fifths of a model file, and only the SSGPDM methods (and the mouth range
// of lip-sync exports) need them; a line animated by any other method never reads them,
// so loading the model costs neither their copies nor their memory.
//
// Contract: has() answers without reading; the first at(s) of a model loaded from a file reads
// state s's record (checked by its own checksum) once, and the first all() every record, from
// the file as it was opened; either throws InputError naming the file when a record it reads
// is damaged, does not fit the model (`check`), or was cut short since (and again at the next
// use). Copies share what was read; at() and all() may be called concurrently.
#pragma once
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/atomic_file.hpp"
#include "gp/sgpdm.hpp"

namespace talkhead {

class StateModels {
 public:
  using Models = std::vector<std::optional<gp::Sgpdm>>;
  // Where a state's record lies in the file (size 0: the state has no model).
  struct Extent {
    std::uint64_t offset = 0, size = 0;
  };
  // Throws InputError(file, problem) when a model read does not fit the model holding it.
  using Check = std::function<void(const gp::Sgpdm&)>;

  // One state's record (an SGPDM record, nothing after it), checked by its own checksum and
  // by `check`; InputError naming `origin` otherwise.
  static gp::Sgpdm read_record(std::string_view record, const std::string& origin, const Check& check);

  StateModels() = default;
  explicit StateModels(Models models);
  StateModels(std::shared_ptr<const OpenFile> file, std::vector<Extent> records, Check check);

  std::size_t size() const;
  bool has(std::size_t state) const;
  const gp::Sgpdm& at(std::size_t state) const;  // requires has(state)
  const Models& all() const;

 private:
  struct Source {
    std::shared_ptr<const OpenFile> file;
    std::vector<Extent> records;
    Check check;
    std::unique_ptr<std::once_flag[]> once;  // per record: a line reads only the states it visits
    Models models;                           // sized to the records; each filled in its once
  };
  const gp::Sgpdm& read(std::size_t state) const;
  std::shared_ptr<Source> source_ = std::make_shared<Source>();
};

}  // namespace talkhead
