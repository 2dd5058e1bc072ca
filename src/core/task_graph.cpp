#include "core/task_graph.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "core/parallel.hpp"
#include "core/progress.hpp"

namespace talkhead {

const std::string& TaskInputs::at(const std::string& id) const {
  const auto it = inputs_.find(id);
  if (it == inputs_.end()) throw std::out_of_range("task input '" + id + "' is not one of the task's inputs");
  return *it->second;
}

void TaskGraph::add(Task task) {
  if (index_.count(task.id)) throw std::invalid_argument("task graph: a second task '" + task.id + "'");
  for (const auto& in : task.inputs)
    if (!index_.count(in)) throw std::invalid_argument("task graph: '" + task.id + "' reads '" + in + "', not added before it");
  index_[task.id] = tasks_.size();
  tasks_.push_back(std::move(task));
}

const Task& TaskGraph::task(const std::string& id) const {
  const auto it = index_.find(id);
  if (it == index_.end()) throw std::out_of_range("task graph: no task '" + id + "'");
  return tasks_[it->second];
}

std::string TaskGraph::run(const std::string& id, const std::map<std::string, std::string>& inputs) const {
  const Task& t = task(id);
  std::map<std::string, const std::string*> in;
  for (const auto& name : t.inputs) {
    const auto it = inputs.find(name);
    if (it == inputs.end()) throw std::invalid_argument("task '" + id + "' needs the result of '" + name + "'");
    in[name] = &it->second;
  }
  return run_task(t, TaskInputs(std::move(in)), 0);
}

std::string run_task(const Task& task, const TaskInputs& inputs, int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const SerialBlas serial;
  const int before = omp_get_max_threads();
  omp_set_num_threads(task.wide ? threads : 1);
  struct Restore {
    int n;
    ~Restore() { omp_set_num_threads(n); }
  } restore{before};
  return task.run(inputs);
}

namespace {

// The run's shared state; every field under `mutex`.
struct Scheduler {
  const TaskGraph& graph;
  std::vector<std::vector<std::size_t>> inputs;  // task indices each task reads
  std::vector<char> started, finished;
  std::vector<std::exception_ptr> errors;
  std::size_t running = 0, completed = 0;
  bool failed = false;
  std::mutex mutex;
  std::condition_variable changed;

  explicit Scheduler(const TaskGraph& g) : graph(g) {
    const auto& tasks = g.tasks();
    std::map<std::string, std::size_t> at;
    for (std::size_t i = 0; i < tasks.size(); ++i) at[tasks[i].id] = i;
    inputs.resize(tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i)
      for (const auto& in : tasks[i].inputs) inputs[i].push_back(at.at(in));
    started.assign(tasks.size(), 0);
    finished.assign(tasks.size(), 0);
    errors.resize(tasks.size());
  }

  // The first task, in the order added, that is not started and whose inputs are finished.
  std::optional<std::size_t> ready() const {
    for (std::size_t i = 0; i < started.size(); ++i)
      if (!started[i] && std::all_of(inputs[i].begin(), inputs[i].end(), [&](std::size_t k) { return finished[k]; }))
        return i;
    return std::nullopt;
  }
  bool over() const { return completed == started.size() || (failed && running == 0); }
  // The tasks running now, for the progress bar.
  std::string now_running() const {
    std::string out;
    for (std::size_t i = 0; i < started.size(); ++i)
      if (started[i] && !finished[i] && !errors[i]) out += (out.empty() ? "" : ", ") + graph.tasks()[i].id;
    return out;
  }
};

}  // namespace

LocalRun run_locally(const TaskGraph& graph, const LocalRunOptions& options) {
  const int threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  const auto& tasks = graph.tasks();
  Scheduler s(graph);
  LocalRun run;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&](std::chrono::steady_clock::time_point t) { return std::chrono::duration<double>(t - t0).count(); };
  Progress progress(options.progress_label, tasks.size());
  std::mutex done_mutex;
  auto worker = [&] {
    const Progress::Silence silence;  // the tasks' own bars would overwrite this one
    std::unique_lock lock(s.mutex);
    for (;;) {
      std::optional<std::size_t> next;
      s.changed.wait(lock, [&] { return s.over() || (!s.failed && (next = s.ready())); });
      if (!next) return;
      const std::size_t i = *next;
      s.started[i] = 1;
      ++s.running;
      // Every step may throw (an allocation): each error is the task's, so that none leaves
      // the thread (which would terminate the program).
      std::exception_ptr error;
      std::map<std::string, const std::string*> in;
      try {
        progress.set_detail(s.now_running());
        for (std::size_t k : s.inputs[i]) in[tasks[k].id] = &run.results.at(tasks[k].id);
      } catch (...) {
        error = std::current_exception();
      }
      lock.unlock();
      const auto start = std::chrono::steady_clock::now();
      std::string result;
      if (!error) try {
          result = run_task(tasks[i], TaskInputs(std::move(in)), threads);
          if (options.done) {
            std::lock_guard g(done_mutex);
            options.done(tasks[i], result);
          }
        } catch (...) {
          error = std::current_exception();
        }
      const auto end = std::chrono::steady_clock::now();
      progress.tick();
      lock.lock();
      --s.running;
      if (!error) try {
          run.timings.push_back({tasks[i].id, tasks[i].inputs, since(start),
                                 std::chrono::duration<double>(end - start).count(), result.size()});
          run.results[tasks[i].id] = std::move(result);
          s.finished[i] = 1;
          ++s.completed;
          progress.set_detail(s.now_running());
        } catch (...) {
          error = std::current_exception();
        }
      if (error) {
        s.errors[i] = error;
        s.failed = true;
      }
      s.changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const auto& e : s.errors)
    if (e) std::rethrow_exception(e);
  run.seconds = since(std::chrono::steady_clock::now());
  return run;
}

std::vector<std::string> critical_path(const std::vector<TaskTiming>& timings, double* seconds) {
  // Longest path in a DAG: a task's inputs finished before it, so finishing order is topological.
  std::vector<const TaskTiming*> order;
  for (const auto& t : timings) order.push_back(&t);
  std::stable_sort(order.begin(), order.end(),
                   [](const TaskTiming* a, const TaskTiming* b) { return a->start + a->seconds < b->start + b->seconds; });
  std::map<std::string, std::pair<double, std::string>> best;  // id -> (path seconds, previous)
  std::string last;
  double longest = 0;
  for (const TaskTiming* t : order) {
    std::pair<double, std::string> b{0, ""};
    for (const auto& in : t->inputs)
      if (const auto it = best.find(in); it != best.end() && it->second.first > b.first) b = {it->second.first, in};
    b.first += t->seconds;
    best[t->id] = b;
    if (b.first > longest || last.empty()) {
      longest = b.first;
      last = t->id;
    }
  }
  std::vector<std::string> path;
  for (std::string id = last; !id.empty(); id = best.at(id).second) path.insert(path.begin(), id);
  if (seconds) *seconds = longest;
  return path;
}

}  // namespace talkhead
