"""talkhead on a Dask cluster: training, batches of lines and evaluation as Dask tasks.

    from distributed import Client
    import talkhead.distributed as thd

    client = Client("tcp://scheduler:8786")          # or distributed.LocalCluster()
    model = thd.train(client, "grid-s1", split="grid-s1/splits/train.txt",
                      validation="grid-s1/splits/validation.txt", out="s1.thm", cache="/shared/cache")
    thd.synth_batch(client, "s1.thm", "lines.txt", "out/")
    table = thd.evaluate(client, "s1.thm", "grid-s1", split="grid-s1/splits/test.txt")

Every worker reads the corpus, the model, the batch list and its media, and the cache from
the same paths as the client (a cluster's shared file system): give them as paths that every
machine sees, and give cache= a shared directory (each process's default is its own
$TALKHEAD_CACHE or ~/.cache/talkhead). Workers return their results as bytes; the client
assembles them and writes every output file, so a worker lost mid-task leaves nothing
half-written: Dask runs its tasks again elsewhere.

A worker whose talkhead or numerical libraries differ from the client's (talkhead.versions())
is refused with talkhead.Error: its results would not be the bytes one machine computes. On
identical machines and packages, train() writes the bytes `talkhead train` writes,
synth_batch() the files of `talkhead synth --batch`, and evaluate() the table of
`talkhead eval --json`.
"""
import json
import os
import socket
import shutil
import tempfile
import threading
import uuid

import talkhead

__all__ = ["train", "synth_batch", "evaluate"]


_tuned = False


def _check_versions(client_versions):
    global _tuned
    if not _tuned:  # once per worker process, before its first task
        talkhead._talkhead._tune_allocator_for_workers()
        _tuned = True
    here = talkhead.versions()
    if here == client_versions:
        return
    keys = sorted(set(here) | set(client_versions))
    differences = ", ".join(f"{k}: {client_versions.get(k, 'none')} on the client, {here.get(k, 'none')} here"
                            for k in keys if here.get(k) != client_versions.get(k))
    raise talkhead.Error(f"worker {socket.gethostname()} (pid {os.getpid()}): its talkhead or numerical libraries "
                         f"differ from the client's, so its results would too ({differences})")


_lock = threading.Lock()  # a worker may run tasks on several threads
_graphs = {}   # per worker process: the last training's graph, by its request
_models = {}   # per worker process: the last model, by path and modification time


def _graph(spec):
    key = json.dumps(spec, sort_keys=True)
    with _lock:
        graph = _graphs.get(key)
        if graph is None:
            graph = talkhead.TrainingGraph(spec["corpus"], split=spec["split"], validation=spec["validation"],
                                           cache=spec["cache"], options=spec["options"], skip_bad=spec["skip_bad"],
                                           hold_out=spec["hold_out"])
            _graphs.clear()  # one training at a time per process is the common case
            _graphs[key] = graph
        return graph


def _model(path):
    key = (path, os.stat(path).st_mtime_ns)
    with _lock:
        model = _models.get(key)
        if model is None:
            model = talkhead.Model.load(path)
            _models.clear()
            _models[key] = model
        return model


def _run_training_task(versions, spec, task, input_ids, *inputs):
    _check_versions(versions)
    return _graph(spec).run(task, dict(zip(input_ids, inputs)))


def _str(path):
    return "" if path is None else os.fspath(path)


def train(client, corpus, *, split=None, validation=None, out, cache=None, options=None, skip_bad=False,
          hold_out=True, retries=1, on_skipped=None):
    """Trains a model as `talkhead train` does, each task of its graph a Dask task; writes `out`
    (atomically) and returns the talkhead.Model. options= as talkhead.train's; on_skipped(message)
    is called for each sentence left out with skip_bad=True. Without validation=, a share of the
    training sentences is held out to validate, as by `talkhead train`, unless hold_out=False."""
    spec = {"corpus": _str(corpus), "split": _str(split), "validation": _str(validation), "cache": cache,
            "options": dict(options or {}), "skip_bad": bool(skip_bad), "hold_out": bool(hold_out)}
    graph = _graph(spec)  # here: the task list (it reads the corpus listing and split files only)
    versions = talkhead.versions()
    run = uuid.uuid4().hex[:12]
    futures = {}
    tasks = graph.tasks
    for rank, (task, inputs, _wide) in enumerate(tasks):
        # The graph's order first, as `talkhead train` runs it: the long networks start as soon
        # as their input is ready, and the state models fill the other workers.
        futures[task] = client.submit(_run_training_task, versions, spec, task, inputs,
                                      *[futures[i] for i in inputs], key=f"talkhead-train-{run}-{task}",
                                      pure=False, retries=retries, priority=len(tasks) - rank)
    # Only what the model is made of comes back here (and the front end's, which lists the
    # sentences left out); Dask frees every other result once the tasks reading it are done.
    wanted = {t: f for t, f in futures.items() if t == "model" or t.startswith(("scores/", "frontend/"))}
    for task, future in futures.items():
        if task not in wanted:
            future.release()
    try:
        results = dict(zip(wanted, client.gather(list(wanted.values()))))
    finally:
        for f in wanted.values():
            f.release()
    if on_skipped:
        for task, result in results.items():
            for message in graph.skipped(task, result):
                on_skipped(message)
    model = graph.model(results)
    model.save(os.fspath(out))
    return model


def _synth_line(versions, model, batch, index, name, method):
    _check_versions(versions)
    work = tempfile.mkdtemp(prefix="talkhead-line-")
    try:
        summary, files = talkhead.synthesize_batch_line(_model(model), batch, index, work=os.path.join(work, name),
                                                        output=name, method=method)
        return {"ok": True, "summary": summary, "files": files}
    except talkhead.Error as e:  # the line's own failure: reported for it, the batch goes on
        return {"ok": False, "error": str(e)}
    except MemoryError:  # as synth --batch reports a line that runs out of memory
        return {"ok": False, "error": f"{batch}: line {index + 1}: out of memory while animating it"}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _write_line(outdir, name, files):
    directory = os.path.join(outdir, name)
    os.makedirs(directory, exist_ok=True)
    for file, data in files.items():
        part = os.path.join(directory, f".{file}.part")
        with open(part, "wb") as f:
            f.write(data)
        os.replace(part, os.path.join(directory, file))


def synth_batch(client, model, lines, outdir, *, method="", retries=1):
    """`talkhead synth --batch LINES -o OUTDIR`: one Dask task per line, each line's files written
    into OUTDIR/NAME/ here as its task finishes. Returns synth --batch's summary
    ({"lines": [{"name", "media", "ok", ...}], "failed": n}); a failed line is reported in it and
    the others go on."""
    batch = talkhead.batch_lines(os.fspath(lines))
    versions = talkhead.versions()
    run = uuid.uuid4().hex[:12]
    futures = {client.submit(_synth_line, versions, os.fspath(model), os.fspath(lines), i, name, method,
                             key=f"talkhead-line-{run}-{i}", pure=False, retries=retries): i
               for i, (name, _media) in enumerate(batch)}
    os.makedirs(outdir, exist_ok=True)
    done = [None] * len(batch)
    try:
        _collect(futures, batch, os.fspath(outdir), done)
    finally:  # a batch stopped by an error (a refused worker, a lost one) leaves nothing running
        client.cancel([f for f in futures if not f.done()])
    return {"lines": done, "failed": sum(1 for e in done if not e["ok"])}


def _collect(futures, batch, outdir, done):
    from distributed import as_completed

    for future in as_completed(futures):
        i = futures[future]
        result = future.result()
        future.release()
        name, media = batch[i]
        entry = {"name": name, "media": media, "ok": result["ok"]}
        if result["ok"]:
            _write_line(outdir, name, result["files"])
            summary = result["summary"]
            for key in ("video", "compare"):  # named under OUTDIR, as synth --batch names them
                if key in summary:
                    summary[key] = os.path.join(outdir, summary[key])
            if "exports" in summary:
                summary["exports"] = [os.path.join(outdir, e) for e in summary["exports"]]
            entry.update(summary)
        else:
            entry["error"] = result["error"]
        done[i] = entry


def _evaluate_shard(versions, model, corpus, split, shard, methods, recognize, cache):
    _check_versions(versions)
    return json.dumps(talkhead.evaluate_shard(_model(model), corpus, split=split, shard=shard, methods=methods,
                                              recognize=recognize, cache=cache))


def evaluate(client, model, corpus, *, split=None, methods=(), recognize=False, shards=None, cache=None,
             retries=1):
    """`talkhead eval --json`: the split cut into `shards` (default: two per worker thread) by the
    stable partition of `eval --shard`, one Dask task each, merged as `eval --merge` merges them:
    the table of one run, bit for bit."""
    if shards is None:
        shards = max(1, 2 * sum(client.nthreads().values()))
    versions = talkhead.versions()
    run = uuid.uuid4().hex[:12]
    futures = [client.submit(_evaluate_shard, versions, os.fspath(model), os.fspath(corpus), _str(split),
                             f"{i}/{shards}", list(methods), bool(recognize), cache,
                             key=f"talkhead-eval-{run}-{i}", pure=False, retries=retries)
               for i in range(shards)]
    texts = client.gather(futures)
    merged = talkhead.merge_evaluations([(f"shard {i}/{shards}", t) for i, t in enumerate(texts)])
    merged["corpus"] = os.fspath(corpus)
    merged["split"] = _str(split)
    return merged
