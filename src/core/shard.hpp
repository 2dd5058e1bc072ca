// One shard of a piece of work split among N jobs, as batch schedulers run it (Slurm arrays,
// GNU parallel, `JOB=1:N` recipes): `--shard I/N` takes the items whose name falls in part I.
//
// Contract: the partition is by name alone (XXH3-64 of the name's bytes, modulo N), so it is
// stable whatever the order or number of the other items, the machine or the run, and the N
// shards together hold every item exactly once. parse() throws InputError("--shard", ...)
// unless the text is "I/N" with 0 <= I < N <= 100000.
#pragma once
#include <cstddef>
#include <string>

namespace talkhead {

struct Shard {
  std::size_t index = 0, count = 1;  // the whole work by default
  static Shard parse(const std::string& text);
  bool holds(const std::string& name) const;
  bool whole() const { return count == 1; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

}  // namespace talkhead
