// talkhead cache check|clear: inspect and empty the cache of features, labels and fits.
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/frontend_options.hpp"
#include "cli/json_output.hpp"
#include "core/cache.hpp"
#include "core/error.hpp"

namespace talkhead::cli {
namespace {

struct CacheCommand {
  CacheDirArg dir;
  bool repair = false, json = false;
  Cache cache() const { return dir.open(); }
};

int run_check(const CacheCommand& c) {
  const Cache cache = c.cache();
  const CacheReport r = cache.check(c.repair);
  if (c.json) {
    nlohmann::json j = {{"directory", cache.dir().string()}, {"entries", r.entries}, {"bytes", r.bytes},
                        {"damaged", r.damaged}, {"temporaries", r.temporaries}, {"repaired", c.repair}};
    print_json(j);
  } else {
    std::cout << "directory    " << cache.dir().string() << "\n"
              << "entries      " << r.entries << " (" << r.bytes / 1024 << " KiB)\n"
              << "damaged      " << r.damaged << (c.repair && r.damaged ? " (deleted)" : "") << "\n"
              << "temporaries  " << r.temporaries << (c.repair && r.temporaries ? " (deleted)" : "") << "\n";
  }
  // Damage is harmless (get() recomputes it) but a check that hides it would be useless.
  if ((r.damaged || r.temporaries) && !c.repair)
    throw InputError(cache.dir().string(), std::to_string(r.damaged) + " damaged entries and " +
                                               std::to_string(r.temporaries) +
                                               " stray temporaries (--repair deletes them)");
  return 0;
}

int run_clear(const CacheCommand& c) {
  const Cache cache = c.cache();
  std::cout << "removed " << cache.clear() << " files from " << cache.dir().string() << "\n";
  return 0;
}

}  // namespace

void add_cache_commands(CLI::App& app, Actions& actions) {
  auto* group = app.add_subcommand("cache", "Inspect or empty the cache of features, labels and AAM fits");
  group->require_subcommand(1);
  auto check = std::make_shared<CacheCommand>();
  auto* c = group->add_subcommand("check", "Verify every cache entry's size and checksum");
  check->dir.add_to(c);
  c->add_flag("--repair", check->repair, "Delete damaged entries and stray temporaries");
  c->add_flag("--json", check->json, "Print the report as JSON");
  actions.push_back({c, [check] { return run_check(*check); }});
  auto clear = std::make_shared<CacheCommand>();
  auto* k = group->add_subcommand("clear", "Delete every cache entry");
  clear->dir.add_to(k);
  actions.push_back({k, [clear] { return run_clear(*clear); }});
}

}  // namespace talkhead::cli
