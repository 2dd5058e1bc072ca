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

const StateModels::Models& StateModels::all() const {
  Source& s = *source_;
  if (!s.file) return s.models;
  // A throw leaves the flag unset: each use reports the damage again.
  std::call_once(s.once, [&s] {
    const std::string origin = s.file->path().string();
    Models models(s.records.size());
    for (std::size_t k = 0; k < s.records.size(); ++k) {
      if (s.records[k].size == 0) continue;
      models[k] = read_record(s.file->read(s.records[k].offset, s.records[k].size), origin, s.check);
    }
    s.models = std::move(models);
  });
  return s.models;
}

const gp::Sgpdm& StateModels::at(std::size_t state) const {
  if (!has(state)) throw std::logic_error("StateModels::at: state " + std::to_string(state) + " has no model");
  return *all()[state];
}

}  // namespace talkhead
