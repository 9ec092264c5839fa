#!/usr/bin/env python3
"""The job as systemd/hrr-gateway.service runs it, as far as a machine without systemd can reproduce:
hrr-launch --local (the gateway and two display nodes) as an unprivileged user (nobody), with
no-new-privileges, empty capability sets and bounding set (CapabilityBoundingSet=, NoNewPrivileges=),
a /tmp of its own (PrivateTmp=: a private mount namespace with a fresh tmpfs) and umask 0077 (UMask=),
its working directory a state directory of its own. It must reach the render server, show frames on
every node, serve its status endpoint behind its token, write its swap logs and snapshots readable by
its user alone, and stop on SIGTERM with exit 0. Checked in each rank's /proc: the user, NoNewPrivs,
CapBnd, CapEff, and that the host's /tmp is out of its sight. The namespaces, address families and
system-call filter of the unit are checked statically only (tests/cli/example_configs.sh).

usage: sandboxed_job.py HRR-LAUNCH HRR-RENDER-SERVER"""
import json
import os
import pwd
import shutil
import stat
import sys
import tempfile
import urllib.request

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "support"))
from cluster_job import ClusterJob, motorbike_wall_config, write_config  # noqa: E402
from job_checks import Problems  # noqa: E402
from render_server import start_render_server, stop_process  # noqa: E402

launcher, render_server = (os.path.abspath(a) for a in sys.argv[1:3])
problems = Problems()
check = problems.check
TOKEN = "sandbox token 0123456789"

if os.geteuid() != 0 or not shutil.which("unshare") or not shutil.which("setpriv"):
    raise SystemExit("this test needs root (to drop it), unshare and setpriv (util-linux)")
nobody = pwd.getpwnam("nobody")
# The unit's StateDirectory: outside /tmp (which the sandbox replaces), owned by the service's user.
work = tempfile.mkdtemp(prefix="hrr-sandboxed-", dir="/var/tmp")
os.chmod(work, 0o700)
server, port = start_render_server(render_server)
config = motorbike_wall_config(port, 2, 240, display={"rate_hz": 30, "swap_log": "swaps-{rank}.csv", "snapshot_dir": "snapshots"})
config["status"] = {"listen": "127.0.0.1:0", "token_file": "token"}
config["tracking"] = {"source": "scripted", "head": [0, 1.2, 0.3], "script": {"path": "sway", "period_s": 4, "radius_m": 0.1}}
with open(os.open(os.path.join(work, "token"), os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
    f.write(TOKEN + "\n")
config_path = write_config(work, config)
for name in (work, os.path.join(work, "token"), config_path):
    os.chown(name, nobody.pw_uid, nobody.pw_gid)
marker = tempfile.NamedTemporaryFile(prefix="hrr-host-tmp-", dir="/tmp")  # the host's /tmp: the job must not see it

# The programs are bound into the state directory first: the fresh /tmp would hide a build that lives
# under /tmp (a clone there), as PrivateTmp= hides nothing but /tmp.
sandbox = ["unshare", "--mount", "--propagation", "private", "--", "sh", "-c",
           'bin=$1 work=$2; shift 2; mkdir -p "$work/bin" && mount --bind "$bin" "$work/bin" && '
           'mount -t tmpfs -o mode=1777,size=256m tmpfs /tmp && umask 077 && exec setpriv --reuid=nobody --regid=nogroup --clear-groups '
           '--no-new-privs --bounding-set=-all --inh-caps=-all "$@"', "sandbox", os.path.dirname(launcher), work]
environment = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": work, "LANG": "C.UTF-8"}
for key in ("ASAN_OPTIONS", "UBSAN_OPTIONS", "TSAN_OPTIONS", "GLIBC_TUNABLES"):
    if key in os.environ:
        environment[key] = os.environ[key]
job = None
try:
    job = ClusterJob(os.path.join(work, "bin", os.path.basename(launcher)), config_path, work, env=environment, wrapper=sandbox)

    def status():
        request = urllib.request.Request(job.base + "/status", headers={"Authorization": f"Bearer {TOKEN}"})
        with urllib.request.urlopen(request, timeout=10) as r:
            return json.load(r)
    job.status = status
    s = job.wait_until(lambda s: s["frames"]["complete"] >= 3 and all(n["presented_frame"] >= 2 for n in s["nodes"]), 60,
                       "frames on every node from inside the sandbox")
    print(f"sandboxed job: {s['frames']['complete']} frames complete, nodes at frames {[n['presented_frame'] for n in s['nodes']]}", flush=True)

    ranks = job.ranks()
    check(sorted(ranks) == [0, 1, 2], f"ranks {sorted(ranks)}")
    for rank, pid in sorted(ranks.items()):
        with open(f"/proc/{pid}/status") as f:
            fields = dict(line.rstrip("\n").split(":\t", 1) for line in f if ":\t" in line)
        check(fields["Uid"].split()[0] == str(nobody.pw_uid), f"rank {rank} runs as uid {fields['Uid']}")
        check(fields["NoNewPrivs"] == "1", f"rank {rank}: NoNewPrivs {fields['NoNewPrivs']}")
        for caps in ("CapEff", "CapPrm", "CapBnd", "CapInh"):
            check(int(fields[caps], 16) == 0, f"rank {rank}: {caps} {fields[caps]}")
        check(not os.path.exists(f"/proc/{pid}/root{marker.name}"), f"rank {rank} sees the host's /tmp")
    print(f"each rank: uid {nobody.pw_uid}, NoNewPrivs 1, no capabilities, a /tmp of its own", flush=True)

    code = job.stop(timeout=30)
    check(code == 0, f"hrr-launch exited {code}")
    written = [os.path.join(root, name) for root, _, names in os.walk(work) for name in names if name != "token"]
    outputs = [p for p in written if p.endswith(".csv") or p.endswith(".png")]
    check(len([p for p in outputs if p.endswith(".csv")]) == 2 and len([p for p in outputs if p.endswith(".png")]) == 2,
          f"swap logs and snapshots: {sorted(os.path.relpath(p, work) for p in outputs)}")
    for path in outputs:
        mode = stat.S_IMODE(os.stat(path).st_mode)
        check(mode & 0o077 == 0, f"{os.path.relpath(path, work)} has mode {mode:o}: readable beyond its user (UMask=0077)")
        check(os.stat(path).st_uid == nobody.pw_uid, f"{os.path.relpath(path, work)} is not nobody's")
    print(f"stopped: hrr-launch exited {code}; {len(outputs)} outputs, each mode 600 and nobody's", flush=True)
finally:
    if job:
        job.stop()
    stop_process(server)
    marker.close()
    shutil.rmtree(work, ignore_errors=True)

problems.verdict("sandboxed job: ran and stopped as the unit runs it", job.log if job else ())
