// Work as a graph of tasks: each task a function of the bytes its input tasks returned, giving
// bytes of its own. The graph says nothing about where a task runs: run_locally() runs it on
// this machine's cores; another executor (Dask through the Python module, a batch system)
// may run each task in another process, handing it its inputs' bytes.
//
// Why bytes: a task's result must travel between processes unchanged, so that any executor
// gives the same final bytes as the local one. A task reads only its inputs and the files
// every worker shares (the corpus, the content-addressed cache).
//
// Contract: tasks are added after every task they read (the order added is a topological
// order) and ids are unique (std::invalid_argument otherwise). A task's result may depend only
// on its inputs' bytes, never on the thread count or on which executor runs it.
// run_locally() runs ready tasks (each as run_task() does) in the order they were added, at
// most `threads` at once (a wide one with `threads` OpenMP threads of its own); the first task
// to fail (in the order added) stops the run, and its exception is rethrown once the tasks
// already running have finished.
#pragma once
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace talkhead {

// The bytes of a task's inputs, by id.
class TaskInputs {
 public:
  explicit TaskInputs(std::map<std::string, const std::string*> inputs) : inputs_(std::move(inputs)) {}
  // The bytes of input `id`; std::out_of_range for an id the task does not read.
  const std::string& at(const std::string& id) const;

 private:
  std::map<std::string, const std::string*> inputs_;
};

struct Task {
  std::string id;                   // "stage" or "stage/part"
  std::vector<std::string> inputs;  // ids of the tasks whose results it reads
  std::function<std::string(const TaskInputs&)> run;
  // It runs OpenMP loops of its own across every core (run_task gives it the threads it is
  // asked for; the other tasks run single-threaded, one task a core).
  bool wide = false;
};

class TaskGraph {
 public:
  void add(Task task);
  const std::vector<Task>& tasks() const { return tasks_; }
  // The task with this id; std::out_of_range otherwise.
  const Task& task(const std::string& id) const;
  // Runs one task, given the bytes of its inputs by id (what another executor calls), as
  // run_task() runs it on every core of this machine.
  std::string run(const std::string& id, const std::map<std::string, std::string>& inputs) const;

 private:
  std::vector<Task> tasks_;
  std::map<std::string, std::size_t> index_;
};

// Runs a task as every executor must: single-threaded BLAS and, unless the task is wide, one
// OpenMP thread (else `threads`, 0: every core); the caller's settings are restored after.
// Why: a multi-threaded BLAS rounds differently with its thread count (core/parallel.hpp).
std::string run_task(const Task& task, const TaskInputs& inputs, int threads);

struct TaskTiming {
  std::string id;
  std::vector<std::string> inputs;
  double start = 0, seconds = 0;  // since the run started; wall time
  std::size_t bytes = 0;          // of its result
};

// The chain of tasks, each an input of the next, whose seconds add up to the most: what no
// number of cores can shorten. Ids in order (empty for no timings).
std::vector<std::string> critical_path(const std::vector<TaskTiming>& timings, double* seconds = nullptr);

struct LocalRun {
  std::map<std::string, std::string> results;  // every task's, by id
  std::vector<TaskTiming> timings;             // in the order the tasks finished
  double seconds = 0;
};

struct LocalRunOptions {
  int threads = 0;  // 0: every core
  // Called after each task, one call at a time (from the thread that ran it); may be empty.
  std::function<void(const Task&, const std::string& result)> done;
  std::string progress_label = "tasks";  // the progress bar's (core/progress.hpp)
};

LocalRun run_locally(const TaskGraph& graph, const LocalRunOptions& options = {});

}  // namespace talkhead
