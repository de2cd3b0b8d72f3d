#!/usr/bin/python3
"""radiopt_batch k8s writes a Kubernetes Indexed Job that a real YAML parser
reads and the Kubernetes API's own Python models accept.

Usage: k8s_job_test.py TOOLS_DIR TESTDATA_DIR

Plans the lamp-box sweep (testdata/batch/lamp_sweep.json, 6 tasks), writes the
job with and without a volume claim, parses it with PyYAML (python3-yaml) and
checks the Indexed Job fields: apiVersion batch/v1, kind Job, completionMode
Indexed, completions N, parallelism K, restartPolicy Never, the command
(radiopt_batch run --out=DIR --threads=C), the JOB_COMPLETION_INDEX variable
from the pod's completion-index annotation and the batch folder's volume.
Then it deserialises the document into kubernetes.client.V1Job (Debian's
python3-kubernetes, API 1.22) and serialises it back: a misspelt or misplaced
key, a wrong type or a missing required field does not survive that round
trip. Keys newer than the client's API (backoffLimitPerIndex, Kubernetes
1.28+) are checked here by value and left out of the round trip.

Not tested here (no cluster in the test command): that an API server admits
the job and that pods run; `kubectl apply --dry-run=client` needs a server.
Both python3-yaml and python3-kubernetes are installed by setup.sh's test
mode; a missing one fails the test.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import yaml
from kubernetes import client

NEWER_THAN_CLIENT = {("spec", "backoffLimitPerIndex")}


def fail(message):
    print("k8s_job_test: FAIL: " + message)
    sys.exit(1)


def expect(condition, message):
    if not condition:
        fail(message)


def run(args):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        fail(" ".join(args) + " exited " + str(result.returncode) + ":\n" + result.stdout +
             result.stderr)
    return result.stdout


def without(doc, path):
    doc = dict(doc)
    if len(path) == 1:
        doc.pop(path[0], None)
    elif path[0] in doc:
        doc[path[0]] = without(doc[path[0]], path[1:])
    return doc


def check_job(path, batch_dir, tasks, parallelism, cpus, claim):
    with open(path, encoding="utf-8") as f:
        docs = list(yaml.safe_load_all(f))
    expect(len(docs) == 1, "%s: %d YAML documents, expected 1" % (path, len(docs)))
    job = docs[0]
    expect(job["apiVersion"] == "batch/v1", "apiVersion %r" % job["apiVersion"])
    expect(job["kind"] == "Job", "kind %r" % job["kind"])
    spec = job["spec"]
    expect(spec["completionMode"] == "Indexed", "completionMode %r" % spec["completionMode"])
    expect(spec["completions"] == tasks, "completions %r, expected %d" % (spec["completions"], tasks))
    expect(spec["parallelism"] == parallelism,
           "parallelism %r, expected %d" % (spec["parallelism"], parallelism))
    expect(spec["backoffLimitPerIndex"] == 1, "backoffLimitPerIndex %r" % spec.get("backoffLimitPerIndex"))
    pod = spec["template"]["spec"]
    expect(pod["restartPolicy"] == "Never", "restartPolicy %r" % pod["restartPolicy"])
    expect(len(pod["containers"]) == 1, "%d containers" % len(pod["containers"]))
    container = pod["containers"][0]
    command = container["command"]
    expect(os.path.basename(command[0]) == "radiopt_batch", "command[0] %r" % command[0])
    expect(command[1:4] == ["run", "--out=" + batch_dir, "--threads=%d" % cpus],
           "command %r" % command)
    env = {e["name"]: e for e in container.get("env", [])}
    expect("JOB_COMPLETION_INDEX" in env, "no JOB_COMPLETION_INDEX in env %r" % container.get("env"))
    expect(env["JOB_COMPLETION_INDEX"]["valueFrom"]["fieldRef"]["fieldPath"] ==
           "metadata.annotations['batch.kubernetes.io/job-completion-index']",
           "JOB_COMPLETION_INDEX from %r" % env["JOB_COMPLETION_INDEX"])
    expect(container["resources"]["requests"]["cpu"] == str(cpus), "cpu request %r" %
           container["resources"])
    mounts = {m["name"]: m["mountPath"] for m in container["volumeMounts"]}
    expect(mounts.get("batch") == batch_dir, "volume mounts %r" % mounts)
    volume = {v["name"]: v for v in pod["volumes"]}["batch"]
    if claim:
        expect(volume["persistentVolumeClaim"]["claimName"] == claim, "volume %r" % volume)
    else:
        expect(volume["hostPath"]["path"] == batch_dir, "volume %r" % volume)

    # The Kubernetes API's models: deserialise, serialise, compare.
    api = client.ApiClient()
    checked = job
    for key_path in NEWER_THAN_CLIENT:
        checked = without(checked, key_path)
    try:
        model = api._ApiClient__deserialize(checked, "V1Job")
    except (ValueError, TypeError) as e:
        fail("%s: kubernetes.client.V1Job refuses it: %s" % (path, e))
    back = api.sanitize_for_serialization(model)
    expect(back == checked, "%s: the V1Job round trip changed the document:\n%r\n%r" %
           (path, checked, back))


def main():
    if len(sys.argv) != 3:
        fail("usage: k8s_job_test.py TOOLS_DIR TESTDATA_DIR")
    tools, testdata = sys.argv[1], sys.argv[2]
    batch = os.path.join(tools, "radiopt_batch")
    work = tempfile.mkdtemp(prefix="radiopt_k8s_test_")
    try:
        batch_dir = os.path.join(work, "sweep")
        run([batch, "plan", "--manifest=" + os.path.join(testdata, "batch", "lamp_sweep.json"),
             "--out=" + batch_dir])
        path = os.path.join(batch_dir, "radiopt_batch.k8s.yaml")
        run([batch, "k8s", "--out=" + batch_dir, "--max_parallel=4", "--cpus_per_task=2",
             "--image=registry.example/radiopt:1", "--volume_claim=radiopt-batches"])
        check_job(path, os.path.abspath(batch_dir), 6, 4, 2, "radiopt-batches")
        run([batch, "k8s", "--out=" + batch_dir, "--max_parallel=10"])
        check_job(path, os.path.abspath(batch_dir), 6, 6, 1, "")
        # A broken document must fail the round trip (the check can fail).
        with open(path, encoding="utf-8") as f:
            job = yaml.safe_load(f)
        job["spec"]["template"]["spec"]["containers"][0]["comand"] = ["x"]
        api = client.ApiClient()
        model = api._ApiClient__deserialize(without(job, ("spec", "backoffLimitPerIndex")), "V1Job")
        expect(api.sanitize_for_serialization(model) != without(job, ("spec", "backoffLimitPerIndex")),
               "a misspelt key survived the round trip")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("k8s_job_test: OK (YAML parsed, Indexed Job fields checked, V1Job round trip)")


if __name__ == "__main__":
    main()
