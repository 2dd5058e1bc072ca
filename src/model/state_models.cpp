#include "model/state_models.hpp"

#include <mutex>
#include <stdexcept>

#include "core/error.hpp"

namespace talkhead {

StateModels::StateModels(Models models) { source_->models = std::move(models); }

StateModels::StateModels(std::shared_ptr<const OpenFile> file, std::vector<Extent> records, Check check) {
  source_->file = std::move(file);
  source_->records = std::move(records);
  source_->check = std::move(check);
  source_->once = std::make_unique<std::once_flag[]>(source_->records.size());
  source_->models.resize(source_->records.size());
}

gp::Sgpdm StateModels::read_record(std::string_view record, const std::string& origin, const Check& check) {
  std::size_t pos = 0;
  gp::Sgpdm model = gp::Sgpdm::read(record, pos, origin);  // its own checksum: the file may have changed
  if (pos != record.size()) throw InputError(origin, "talkhead model has a state model of the wrong size");
  if (check) check(model);
  return model;
}

std::size_t StateModels::size() const {
  return source_->file ? source_->records.size() : source_->models.size();
}

bool StateModels::has(std::size_t state) const {
  if (state >= size()) return false;
  return source_->file ? source_->records[state].size > 0 : source_->models[state].has_value();
}

const gp::Sgpdm& StateModels::read(std::size_t state) const {
  Source& s = *source_;
  // A throw leaves the flag unset: each use reports the damage again.
  std::call_once(s.once[state], [&s, state] {
    const auto& e = s.records[state];
    s.models[state] = read_record(s.file->read(e.offset, e.size), s.file->path().string(), s.check);
  });
  return *s.models[state];
}

const StateModels::Models& StateModels::all() const {
  if (source_->file)
    for (std::size_t k = 0; k < size(); ++k)
      if (has(k)) read(k);
  return source_->models;
}

const gp::Sgpdm& StateModels::at(std::size_t state) const {
  if (!has(state)) throw std::logic_error("StateModels::at: state " + std::to_string(state) + " has no model");
  return source_->file ? read(state) : *source_->models[state];
}

}  // namespace talkhead
