#!/usr/bin/python3
"""Checks of docker/Dockerfile, docker/compose.yaml and docker/hosts.yaml that need no Docker engine.

  check_docker_files.py SOURCE_DIR BUILD_DIR [--dockerfile F] [--compose F] [--hosts F]
      the file checks (exit 0 all hold, 1 one failed, 2 bad usage):
      1. runtime libraries: every shared library of the binaries the image carries (BUILD_DIR/bin,
         as the Dockerfile's COPY selects them) and of the DDS Security plugins comes from a
         package debian:12-slim has or the runtime stage's apt-get install brings (listed, or a
         Depends/Pre-Depends of a listed one); every listed package exists in the apt cache;
         the scripts the image carries have their tools (dds-security: openssl) or are not
         used (plot-run needs gnuplot: without it every run passes --no-plots)
      2. compose and hosts files: one service per scenario node plus the monitor, --host names a
         host, every node on exactly one host, the CAN nodes in one network namespace on one
         --can bus, every path a command uses present in the image
      3. the build stage runs ./scripts/bootstrap.sh build and copies what the build reads
  check_docker_files.py SOURCE_DIR BUILD_DIR --compose-config [--compose F]
      `docker compose -f F config -q`; exit 77 (skip) when there is no `docker compose`.

debian:12-slim is taken as what debootstrap's minbase variant installs: the packages of priority
required or Essential, apt, and their Depends/Pre-Depends (first alternative), resolved in this
machine's apt cache (Debian 12).
"""

import argparse
import fnmatch
import glob
import os
import re
import shlex
import subprocess
import sys

import yaml

CAN_TYPES = {"can-gateway", "rw-driver", "thruster-driver", "gimbal-driver"}
# hil run options that take a value (the rest are flags).
RUN_VALUE_OPTS = {"--hosts", "--host", "--out", "--domain", "--can", "--can-b", "--secure",
                  "--timeout", "--dashboard", "--baseline"}

failures = []


def fail(msg):
    failures.append(msg)
    print("  FAIL " + msg)


def ok(msg):
    print("  ok   " + msg)


def run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


# ---------------------------------------------------------------- Dockerfile model


class Stage:
    def __init__(self, base, name, index):
        self.base, self.name, self.index = base, name, index
        self.workdir = "/"
        self.copies = []   # (from_stage or None, [src...], dest_abs, line)
        self.runs = []     # (command text, line)
        self.envs = []
        self.cmd = None


def parse_dockerfile(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    instrs, buf, start = [], "", 0
    for i, raw in enumerate(lines, 1):
        s = raw.strip()
        if not buf and (not s or s.startswith("#")):
            continue
        if buf and s.startswith("#"):
            continue  # comment lines inside a continued instruction
        if not buf:
            start = i
        if s.endswith("\\"):
            buf += s[:-1] + " "
            continue
        buf += s
        instrs.append((start, buf))
        buf = ""
    stages = []
    for line, text in instrs:
        word, _, rest = text.partition(" ")
        word, rest = word.upper(), rest.strip()
        if word == "FROM":
            parts = rest.split()
            name = parts[2] if len(parts) >= 3 and parts[1].upper() == "AS" else None
            stages.append(Stage(parts[0], name, len(stages)))
            continue
        if not stages:
            continue
        st = stages[-1]
        if word == "WORKDIR":
            st.workdir = os.path.normpath(os.path.join(st.workdir, rest))
        elif word == "COPY":
            if rest.startswith("["):
                raise SystemExit(f"{path}:{line}: COPY in JSON form is not handled by this check")
            toks = shlex.split(rest)
            frm = None
            while toks and toks[0].startswith("--"):
                if toks[0].startswith("--from="):
                    frm = toks[0][len("--from="):]
                toks.pop(0)
            *srcs, dest = toks
            dest_abs = dest if dest.startswith("/") else os.path.join(st.workdir, dest)
            if dest.endswith("/") and not dest_abs.endswith("/"):
                dest_abs += "/"
            st.copies.append((frm, srcs, dest_abs, line))
        elif word == "RUN":
            st.runs.append((rest, line))
        elif word == "ENV":
            st.envs.append(rest)
        elif word == "CMD":
            st.cmd = (rest, line)
    return stages


class Image:
    """Maps a path in a stage of the image to the file on this machine it comes from."""

    def __init__(self, stages, source_dir, build_dir):
        self.stages, self.source_dir, self.build_dir = stages, source_dir, build_dir

    def stage(self, ref):
        for st in self.stages:
            if st.name == ref or str(st.index) == ref:
                return st
        return None

    def build_output(self, st):
        """(path in the stage, directory here) of the build the stage's bootstrap.sh makes."""
        for text, _ in st.runs:
            if "bootstrap.sh" in text:
                m = re.search(r"\bBUILD_DIR=(\S+)", text)
                rel = m.group(1) if m else "build"
                return os.path.normpath(os.path.join(st.workdir, rel)), self.build_dir
        return None

    def resolve(self, st, path):
        """The local path the file at `path` in stage `st` comes from, or None."""
        path = os.path.normpath(path)
        out = self.build_output(st)
        if out and (path == out[0] or path.startswith(out[0] + "/")):
            return os.path.normpath(out[1] + path[len(out[0]):])
        for frm, srcs, dest, _ in reversed(st.copies):
            hit = self._resolve_copy(frm, srcs, dest, path)
            if hit is not None and os.path.exists(hit):
                return hit
        return None

    def _local_src(self, frm, src):
        """Local paths a COPY source stands for (globs expanded)."""
        if frm is None:
            pattern = os.path.normpath(os.path.join(self.source_dir, src))
            return sorted(glob.glob(pattern)) if any(c in src for c in "*?[") else [pattern]
        st = self.stage(frm)
        if st is None:
            return []
        if any(c in os.path.basename(src) for c in "*?["):
            d = self.resolve(st, os.path.dirname(src))
            if d is None or not os.path.isdir(d):
                return []
            return sorted(os.path.join(d, n) for n in os.listdir(d)
                          if fnmatch.fnmatch(n, os.path.basename(src)))
        hit = self.resolve(st, src)
        return [hit] if hit else []

    def _resolve_copy(self, frm, srcs, dest, path):
        many = len(srcs) > 1 or any(c in s for s in srcs for c in "*?[")
        for src in srcs:
            for local in self._local_src(frm, src):
                if os.path.isdir(local):   # a directory: its contents go into dest
                    d = dest.rstrip("/")
                    if path == d:
                        return local
                    if path.startswith(d + "/"):
                        return os.path.join(local, path[len(d) + 1:])
                else:
                    target = (os.path.join(dest, os.path.basename(local))
                              if dest.endswith("/") or many else dest)
                    if os.path.normpath(target) == path:
                        return local
        return None

    def files_under(self, st, image_dir):
        """(image path, local path) of every regular file the stage has under image_dir."""
        found = {}
        for frm, srcs, dest, _ in st.copies:
            for src in srcs:
                many = len(srcs) > 1 or any(c in s for s in srcs for c in "*?[")
                for local in self._local_src(frm, src):
                    if os.path.isdir(local):
                        for root, _, names in os.walk(local):
                            for n in names:
                                lp = os.path.join(root, n)
                                found[os.path.join(dest.rstrip("/"), os.path.relpath(lp, local))] = lp
                    else:
                        target = (os.path.join(dest, os.path.basename(local))
                                  if dest.endswith("/") or many else dest)
                        found[os.path.normpath(target)] = local
        d = image_dir.rstrip("/") + "/"
        return sorted((p, l) for p, l in found.items() if p.startswith(d))


def apt_install_packages(stage):
    pkgs, lines = [], []
    for text, line in stage.runs:
        for part in re.split(r"&&|;|\|\|", text):
            toks = part.split()
            if len(toks) >= 2 and toks[0] == "apt-get" and "install" in toks:
                after = toks[toks.index("install") + 1:]
                pkgs += [t for t in after if not t.startswith("-")]
                lines.append(line)
    return pkgs, lines


# ---------------------------------------------------------------- Debian packages


def apt_show(names):
    """{package: {field: value}} from apt-cache show (candidate versions); unknown names absent."""
    res = {}
    names = sorted(set(names))
    for i in range(0, len(names), 200):
        p = run(["apt-cache", "show", "--no-all-versions"] + names[i:i + 200])
        for block in p.stdout.split("\n\n"):
            fields, key = {}, None
            for ln in block.split("\n"):
                if ln.startswith(" ") and key:
                    fields[key] += " " + ln.strip()
                elif ":" in ln:
                    key, _, val = ln.partition(":")
                    fields[key] = val.strip()
            if "Package" in fields:
                res.setdefault(fields["Package"], fields)
    return res


def closure(roots):
    """{package: root it came through} over Depends/Pre-Depends (first alternative; for a
    virtual package its first provider), from one `apt-cache depends --recurse --important`."""
    p = run(["apt-cache", "depends", "--recurse", "--important"] + sorted(set(roots)))
    deps, providers = {}, {}   # package -> [or-group of names]; virtual -> its providers
    cur, in_group, named = None, False, None
    for ln in p.stdout.splitlines():
        if not ln.startswith(" "):
            cur, in_group, named = ln.strip(), False, None
            deps.setdefault(cur, [])
            continue
        m = re.match(r"^ ([|\s])(?:Pre)?Depends: (\S+)", ln)
        if m:
            named = m.group(2)
            if in_group:
                deps[cur][-1].append(named)
            else:
                deps[cur].append([named])
            in_group = m.group(1) == "|"
        elif ln.startswith("    ") and named is not None:
            providers.setdefault(named, []).append(ln.strip())
    root_set = set(roots)
    def choose(group):
        # apt keeps an alternative that is there already (a root); else it takes the first.
        real = []
        for name in group:
            real += providers.get(name, [name]) if name.startswith("<") else [name]
        return next((r for r in real if r in root_set), real[0] if real else None)
    seen = {r: r for r in roots}
    todo = list(roots)
    while todo:
        nxt = []
        for name in todo:
            for group in deps.get(name, []):
                d = choose(group)
                if d and d not in seen:
                    seen[d] = seen[name]
                    nxt.append(d)
        todo = nxt
    return seen


def slim_baseline():
    p = run(["dpkg-query", "-W", "-f=${Package} ${Priority} ${Essential}\n"])
    # debootstrap (minbase): priority required and Essential, apt, and on Debian 12 usr-is-merged
    # (it picks that over usrmerge for merged /usr).
    roots = ["apt", "usr-is-merged"]
    for ln in p.stdout.splitlines():
        f = ln.split()
        if len(f) >= 2 and (f[1] == "required" or (len(f) > 2 and f[2] == "yes")):
            roots.append(f[0])
    return set(closure(roots))


def owner_packages(libs):
    """{library path: Debian package} from one dpkg -S (tried as given, resolved, and with or
    without /usr: Debian 12 is merged-/usr, dpkg knows one spelling)."""
    cands = {}
    for lib in libs:
        forms = [lib, os.path.realpath(lib)]
        forms += [f[4:] if f.startswith("/usr/") else "/usr" + f for f in list(forms)]
        cands[lib] = forms
    allforms = sorted({f for fs in cands.values() for f in fs})
    p = run(["dpkg", "-S"] + allforms)
    owner = {}
    for ln in p.stdout.splitlines():
        if ln.startswith("diversion "):
            continue
        pkgs, _, path = ln.partition(": ")
        owner.setdefault(path.strip(), pkgs.split(",")[0].split(":")[0].strip())
    return {lib: next((owner[f] for f in forms if f in owner), None) for lib, forms in cands.items()}


def is_elf(path):
    try:
        with open(path, "rb") as f:
            return f.read(4) == b"\x7fELF"
    except OSError:
        return False


def ldd(path):
    """([(soname, resolved path)], [missing sonames])."""
    p = run(["ldd", path])
    libs, missing = [], []
    for ln in p.stdout.splitlines():
        ln = ln.strip()
        if "=>" in ln:
            name, _, rest = ln.partition("=>")
            rest = rest.strip()
            if rest.startswith("not found"):
                missing.append(name.strip())
            elif rest.startswith("/"):
                libs.append((name.strip(), rest.split()[0]))
        elif ln.startswith("/"):
            libs.append((os.path.basename(ln.split()[0]), ln.split()[0]))
    return libs, missing


# ---------------------------------------------------------------- checks


def check_runtime_libraries(df_path, image, runtime, compose):
    print(f"[1] runtime libraries: {df_path}, runtime stage (FROM {runtime.base})")
    listed, lines = apt_install_packages(runtime)
    if not listed:
        fail(f"{df_path}: the runtime stage has no apt-get install")
        return
    ok(f"runtime stage installs (line {lines[0]}): {' '.join(listed)}")
    info = apt_show(listed)
    for pkg in listed:
        if pkg in info:
            ok(f"{pkg}: in the apt cache ({info[pkg].get('Version', '?')})")
        else:
            fail(f"{df_path}:{lines[0]}: package '{pkg}' is not in the apt cache (apt-cache show {pkg})")
    baseline = slim_baseline()
    brought = closure([p for p in listed if p in info])
    ok(f"debian:12-slim baseline: {len(baseline)} packages; the install brings {len(brought)}")

    bins = image.files_under(runtime, "/opt/hil/bin")
    elves = [(ip, lp) for ip, lp in bins if is_elf(lp)]
    if not elves:
        fail(f"{df_path}: no ELF binary lands in /opt/hil/bin (COPY of {image.build_dir}/bin?)")
    # The launcher starts its nodes (hil-<type>), the recorder and the CAN bus server from
    # beside itself: every hil* program the build makes must be in the image.
    in_bin = {os.path.basename(ip) for ip, _ in elves}
    built = sorted(n for n in os.listdir(os.path.join(image.build_dir, "bin"))
                   if (n == "hil" or n.startswith("hil-")) and is_elf(os.path.join(image.build_dir, "bin", n)))
    lacking = [n for n in built if n not in in_bin]
    if lacking:
        fail(f"{df_path}: /opt/hil/bin lacks {', '.join(lacking)} (built in {image.build_dir}/bin)")
    elif built:
        ok(f"/opt/hil/bin has every program of the build: {', '.join(built)}")
    plugin_pkg = "libddsc0debian"
    plugins = [f for f in run(["dpkg", "-L", plugin_pkg]).stdout.split()
               if re.search(r"/libdds_security_\w+\.so$", f)]
    if not plugins:
        fail(f"no DDS Security plugins found on this machine (dpkg -L {plugin_pkg})")
    needs = {}  # package -> [(lib, binary)]
    found = []
    for label, lp in [(ip, lp) for ip, lp in elves] + [(p, p) for p in plugins]:
        libs, missing = ldd(lp)
        for m in missing:
            fail(f"{label}: ldd finds no {m} even on this machine")
        found += [(label, soname, resolved) for soname, resolved in libs]
    found += [("dlopen by --secure", os.path.basename(p), p) for p in plugins]
    owners = owner_packages({r for _, _, r in found})
    for label, soname, resolved in found:
        pkg = owners[resolved]
        if pkg is None:
            fail(f"{label}: {resolved} belongs to no Debian package (dpkg -S)")
            continue
        needs.setdefault(pkg, []).append((soname, label))
    ok(f"ldd of {len(elves)} binaries in /opt/hil/bin and {len(plugins)} DDS Security plugins: "
       f"{len(needs)} packages")
    for pkg in sorted(needs):
        lib, who = needs[pkg][0]
        users = sorted({w for _, w in needs[pkg]})
        if pkg in baseline:
            ok(f"{pkg}: in debian:12-slim ({lib})")
        elif pkg in listed:
            ok(f"{pkg}: listed ({lib}; {len(users)} users)")
        elif pkg in brought:
            ok(f"{pkg}: brought by listed {brought[pkg]} ({lib})")
        else:
            fail(f"{df_path}:{lines[0]}: runtime stage lacks package {pkg}: "
                 f"{lib} needed by {', '.join(users[:4])}{' ...' if len(users) > 4 else ''}")

    scripts = dict(image.files_under(runtime, "/opt/hil/scripts"))
    if "/opt/hil/scripts/dds-security" not in scripts:
        fail(f"{df_path}: scripts/dds-security is not copied to /opt/hil/scripts")
    else:
        ok("scripts/dds-security in /opt/hil/scripts")
        if "openssl" not in listed:
            fail(f"{df_path}:{lines[0]}: scripts/dds-security needs openssl, not installed")
        else:
            ok("openssl installed for scripts/dds-security")
    gnuplot = "gnuplot-nox" in listed or "gnuplot" in listed
    if "/opt/hil/scripts/plot-run" not in scripts:
        fail(f"{df_path}: scripts/plot-run (called by hil run unless --no-plots) is not copied")
    if not gnuplot:
        cmds = []
        if runtime.cmd:
            cmds.append((f"{df_path}:{runtime.cmd[1]} CMD", parse_cmd(runtime.cmd[0])))
        for name, svc in (compose.get("services") or {}).items():
            cmds.append((f"compose service {name}", command_of(svc)))
        for where, c in cmds:
            if c[:2] == ["hil", "run"] and "--no-plots" not in c:
                fail(f"{where}: hil run without --no-plots, but the image has no gnuplot")
        ok("no gnuplot in the image: every hil run in the CMD and compose passes --no-plots"
           if not any("--no-plots" in f for f in failures) else "checked --no-plots")


def parse_cmd(text):
    text = text.strip()
    if text.startswith("["):
        return list(yaml.safe_load(text))
    return shlex.split(text)


def command_of(svc):
    c = svc.get("command")
    if c is None:
        return []
    return [str(x) for x in c] if isinstance(c, list) else shlex.split(str(c))


def options(cmd):
    """(positionals, {option: value or True}) of a hil command line after the subcommand."""
    pos, opts, i = [], {}, 0
    while i < len(cmd):
        a = cmd[i]
        if a.startswith("--"):
            if "=" in a:
                k, v = a.split("=", 1)
                opts[k] = v
            elif a in RUN_VALUE_OPTS or a in ("--listen", "--rate", "--duration"):
                opts[a] = cmd[i + 1] if i + 1 < len(cmd) else None
                i += 1
            else:
                opts[a] = True
        else:
            pos.append(a)
        i += 1
    return pos, opts


def image_path(workdir, p):
    return os.path.normpath(p if p.startswith("/") else os.path.join(workdir, p))


def check_compose(compose_path, compose, hosts_path, image, runtime, df_path):
    print(f"[2] compose and hosts: {compose_path}, {hosts_path}")
    services = compose.get("services") or {}
    if not services:
        fail(f"{compose_path}: no services")
        return
    runs, monitors = {}, {}
    for name, svc in services.items():
        cmd = command_of(svc)
        if cmd[:2] == ["hil", "run"]:
            runs[name] = options(cmd[2:])
        elif cmd[:3] == ["hil", "monitor", "web"]:
            monitors[name] = options(cmd[3:])
        else:
            fail(f"{compose_path}: service {name} runs neither hil run nor hil monitor web: {cmd}")
    ok(f"services: {len(runs)} hil run ({', '.join(runs)}), {len(monitors)} monitor")

    # The image: every path a command uses.
    wd = runtime.workdir
    def in_image(where, p):
        local = image.resolve(runtime, image_path(wd, p))
        if local is None or not os.path.exists(local):
            fail(f"{where}: {p} ({image_path(wd, p)}) is not in the image per {df_path}'s COPY lines")
            return None
        return local

    scenarios = {pos[0] if pos else None for pos, _ in runs.values()}
    if len(scenarios) != 1 or None in scenarios:
        fail(f"{compose_path}: the hil run services do not name one scenario: {sorted(map(str, scenarios))}")
        return
    scen_arg = scenarios.pop()
    scen_local = in_image(f"{compose_path}: scenario", scen_arg)
    if scen_local is None:
        return
    scen = yaml.safe_load(open(scen_local, encoding="utf-8"))
    nodes = {n["name"]: n["type"] for n in scen.get("nodes", [])}
    ok(f"scenario {scen_arg} (in the image from {os.path.relpath(scen_local, image.source_dir)}): "
       f"nodes {', '.join(nodes)}")
    for key in ("spacecraft",):   # files the scenario names, relative to it
        if key in scen:
            p = os.path.normpath(os.path.join(os.path.dirname(image_path(wd, scen_arg)), scen[key]))
            if in_image(f"{scen_arg}: {key}", p):
                ok(f"{key} {scen[key]} -> {p} in the image")

    hosts_args = {o.get("--hosts") for _, o in runs.values()}
    if len(hosts_args) != 1 or None in hosts_args:
        fail(f"{compose_path}: the hil run services do not all pass one --hosts: {sorted(map(str, hosts_args))}")
        return
    hosts_arg = hosts_args.pop()
    hosts_local = in_image(f"{compose_path}: --hosts", hosts_arg)
    if hosts_local and os.path.realpath(hosts_local) != os.path.realpath(hosts_path):
        fail(f"{compose_path}: --hosts {hosts_arg} is {hosts_local} in the image, not the checked {hosts_path}")
    elif hosts_local:
        ok(f"--hosts {hosts_arg} -> {image_path(wd, hosts_arg)} in the image (from {hosts_path})")

    hosts = yaml.safe_load(open(hosts_path, encoding="utf-8")) or {}
    disc = (hosts.get("dds") or {}).get("discovery")
    if disc not in ("multicast", "unicast"):
        fail(f"{hosts_path}: dds.discovery is {disc!r}, not multicast or unicast")
    else:
        ok(f"{hosts_path}: dds.discovery {disc}")
    host_nodes, placed = {}, {}
    for h in hosts.get("hosts") or []:
        name = h.get("name")
        if not name or not h.get("address"):
            fail(f"{hosts_path}: host entry without name or address: {h}")
            continue
        if name in host_nodes:
            fail(f"{hosts_path}: host {name} twice")
        host_nodes[name] = list(h.get("nodes") or [])
        for n in host_nodes[name]:
            placed.setdefault(n, []).append(name)
        addr = h["address"]
        if not re.fullmatch(r"[0-9.]+|[0-9a-fA-F:]*:[0-9a-fA-F:]*", addr):
            svc = services.get(addr)
            if svc is None:
                fail(f"{hosts_path}: host {name}: address {addr} is no compose service (DNS name)")
            elif "network_mode" in svc:
                fail(f"{hosts_path}: host {name}: address {addr} is a service without its own "
                     f"network (network_mode {svc['network_mode']})")
        own = services.get(name, {})
        nm = str(own.get("network_mode", ""))
        if nm.startswith("service:") and addr != nm[len("service:"):]:
            fail(f"{hosts_path}: host {name} shares {nm[len('service:'):]}'s namespace but its "
                 f"address is {addr}")
    for n in nodes:
        if len(placed.get(n, [])) != 1:
            fail(f"{hosts_path}: node {n} is on {len(placed.get(n, []))} hosts {placed.get(n, [])}, not exactly one")
    for n in placed:
        if n not in nodes:
            fail(f"{hosts_path}: node {n} (host {placed[n]}) is not a node of {scen_arg}")
    if all(len(placed.get(n, [])) == 1 for n in nodes) and set(placed) <= set(nodes):
        ok(f"{hosts_path}: every node of {scen_arg} on exactly one host, no other node")

    # One service per node, its --host a host of the file.
    served = {}
    for name, (_, o) in runs.items():
        h = o.get("--host")
        if h not in host_nodes:
            fail(f"{compose_path}: service {name}: --host {h} is not a host of {hosts_path}")
            continue
        if h != name:
            fail(f"{compose_path}: service {name} runs --host {h}: host name and service name differ")
        if len(host_nodes[h]) != 1:
            fail(f"{compose_path}: service {name}: host {h} has nodes {host_nodes[h]}, not one node")
        for n in host_nodes[h]:
            served.setdefault(n, []).append(name)
    for n in nodes:
        if len(served.get(n, [])) != 1:
            fail(f"{compose_path}: node {n} is run by services {served.get(n, [])}, not exactly one")
    if all(len(served.get(n, [])) == 1 for n in nodes):
        ok(f"one service per node: {', '.join(f'{n}->{served[n][0]}' for n in nodes)}")

    domains = {o.get("--domain", "0") for _, o in list(runs.values()) + list(monitors.values())}
    if len(domains) != 1:
        fail(f"{compose_path}: services on different DDS domains: {sorted(domains)}")
    else:
        ok(f"every service on DDS domain {domains.pop()}")

    # Out dirs: distinct, on a volume.
    outs = {}
    for name, (_, o) in runs.items():
        out = o.get("--out")
        if not out:
            fail(f"{compose_path}: service {name}: no --out")
            continue
        out_abs = image_path(wd, out)
        outs.setdefault(out_abs, []).append(name)
        targets = []
        for v in services[name].get("volumes") or []:
            t = v.get("target") if isinstance(v, dict) else str(v).split(":")[1]
            targets.append(t)
        if not any(out_abs == t or out_abs.startswith(t.rstrip("/") + "/") for t in targets):
            fail(f"{compose_path}: service {name}: --out {out} is on no volume (volumes {targets})")
    for out, names in outs.items():
        if len(names) > 1:
            fail(f"{compose_path}: services {names} write the same out dir {out}")
    ok(f"out dirs: {len(outs)} distinct, each on a volume" if all(len(v) == 1 for v in outs.values())
       else "out dirs checked")

    # CAN: one namespace, one bus.
    can_nodes = [n for n, t in nodes.items() if t in CAN_TYPES]
    gws = [n for n, t in nodes.items() if t == "can-gateway"]
    if can_nodes:
        if len(gws) != 1 or len(served.get(gws[0], [])) != 1:
            fail(f"{scen_arg}: not one can-gateway node run by one service: {gws}")
            return
        gw = served[gws[0]][0]
        buses = {}
        for n in can_nodes:
            for s in served.get(n, []):
                buses.setdefault(runs[s][1].get("--can"), []).append(s)
        if len(buses) != 1 or None in buses:
            fail(f"{compose_path}: the CAN nodes' services do not name one --can bus: "
                 + "; ".join(f"{b}: {v}" for b, v in buses.items()))
        else:
            bus = next(iter(buses))
            ok(f"CAN services {', '.join(sorted(sum(buses.values(), [])))} all on --can {bus}")
            gw_nm = services[gw].get("network_mode")
            for n in can_nodes:
                for s in served.get(n, []):
                    nm = services[s].get("network_mode")
                    if bus.startswith("socketcan:"):
                        if nm != "host":
                            fail(f"{compose_path}: service {s}: --can {bus} needs network_mode: host, has {nm}")
                    elif s == gw:
                        if nm is not None and nm != "host":
                            fail(f"{compose_path}: gateway service {s}: network_mode {nm}")
                    elif nm != f"service:{gw}" and not (nm == "host" and gw_nm == "host"):
                        fail(f"{compose_path}: service {s} (node {n}, {nodes[n]}): network_mode {nm}, "
                             f"not service:{gw}: the userspace bus {bus} is only reachable in "
                             f"{gw}'s network namespace")
                    if nm and str(nm).startswith("service:"):
                        for key in ("networks", "ports", "hostname"):
                            if key in services[s]:
                                fail(f"{compose_path}: service {s}: '{key}' with network_mode {nm}")
            if not any(f.startswith(compose_path) and "network_mode" in f for f in failures):
                ok(f"CAN nodes in one network namespace ({gw}'s)")

    # Monitor: listens on every interface, port published.
    if len(monitors) != 1:
        fail(f"{compose_path}: {len(monitors)} monitor services, not one")
    for name, (_, o) in monitors.items():
        listen = str(o.get("--listen", "127.0.0.1:8080"))
        host, _, port = listen.rpartition(":")
        if host not in ("0.0.0.0", "[::]"):
            fail(f"{compose_path}: monitor {name}: --listen {listen} is not reachable from outside the container")
        published = [str(p) for p in services[name].get("ports") or []]
        if not any(p.split(":")[-1].split("/")[0] == port for p in published):
            fail(f"{compose_path}: monitor {name}: port {port} not published (ports {published})")
        else:
            ok(f"monitor {name}: --listen {listen}, published {published}")

    # Every relative path in a command (config/..., docker/...) is in the image.
    for name, svc in services.items():
        for a in command_of(svc):
            if re.match(r"^(config|docker|scripts)/", a) or a.startswith("/opt/hil/") and not a.startswith("/opt/hil/out"):
                if in_image(f"{compose_path}: service {name}", a):
                    pass
    if not any("is not in the image" in f for f in failures):
        ok("every config/, docker/, /opt/hil/ path of the commands is in the image")


def check_build_stage(df_path, image, stages):
    print(f"[3] build stage: {df_path}")
    build = [s for s in stages[:-1]]
    if not build:
        fail(f"{df_path}: no build stage")
        return
    b = build[0]
    hits = [(t, l) for t, l in b.runs if re.search(r"(^|\s|&&)\./scripts/bootstrap\.sh\s+build(\s|$|&&)", t)]
    if not hits:
        fail(f"{df_path}: the build stage (FROM {b.base}) does not RUN ./scripts/bootstrap.sh build")
        return
    ok(f"{df_path}:{hits[0][1]}: RUN {hits[0][0]} (FROM {b.base}, WORKDIR {b.workdir})")
    if b.base not in ("debian:12", "debian:bookworm"):
        fail(f"{df_path}: build stage FROM {b.base}, not debian:12")
    local = image.resolve(b, os.path.join(b.workdir, "scripts/bootstrap.sh"))
    if local is None:
        fail(f"{df_path}: the build stage has no {b.workdir}/scripts/bootstrap.sh (COPY)")
        return
    if not os.access(local, os.X_OK):
        fail(f"{local}: not executable")
    text = open(local, encoding="utf-8").read()
    modes = [set(m.group(1).split("|")) for m in re.finditer(r"^\s*([a-z|]+)\)", text, re.M)]
    if not any("build" in m for m in modes):
        fail(f"{local}: no 'build' mode in its case")
    else:
        ok(f"{os.path.relpath(local, image.source_dir)} exists, executable, has mode build")
    for doc in ("docker/README.md", "README.md"):
        p = os.path.join(image.source_dir, doc)
        if os.path.exists(p) and "bootstrap.sh" in open(p, encoding="utf-8").read():
            ok(f"{doc} uses scripts/bootstrap.sh too")
    # What the CMake build reads is in the stage.
    needed = set()
    top = open(os.path.join(image.source_dir, "CMakeLists.txt"), encoding="utf-8").read()
    needed |= set(re.findall(r"add_subdirectory\(\s*([\w./-]+)", top))
    needed |= set(re.findall(r"include\(\s*(cmake/[\w./-]+)", top))
    needed.add("CMakeLists.txt")
    for root, dirs, names in os.walk(image.source_dir):
        dirs[:] = [d for d in dirs if not d.startswith(".") and not d.startswith("build")
                   and d not in ("node_modules", "out")]
        for n in names:
            if n == "CMakeLists.txt" or n.endswith(".cmake"):
                t = open(os.path.join(root, n), encoding="utf-8", errors="replace").read()
                for m in re.findall(r"\$\{(?:HIL_SOURCE_DIR|CMAKE_SOURCE_DIR|PROJECT_SOURCE_DIR)\}/([\w.-]+)", t):
                    needed.add(m)
    for n in sorted(needed):
        if image.resolve(b, os.path.join(b.workdir, n)) is None:
            fail(f"{df_path}: the build stage lacks {n} (read by the CMake build), no COPY brings it")
    if not any("the build stage lacks" in f for f in failures):
        ok(f"build stage has what the CMake build reads: {', '.join(sorted(needed))}")
    rt = stages[-1]
    if rt.base not in ("debian:12-slim", "debian:bookworm-slim"):
        fail(f"{df_path}: runtime stage FROM {rt.base}, not debian:12-slim")
    else:
        ok(f"runtime stage FROM {rt.base}, WORKDIR {rt.workdir}")
    for base in [s.base for s in stages]:
        if not base.startswith("debian:"):
            fail(f"{df_path}: FROM {base}: the image must come from Debian only")


def compose_config(compose_path):
    print(f"docker compose config: {compose_path}")
    try:
        v = run(["docker", "compose", "version"])
    except FileNotFoundError:
        print("SKIP: no docker CLI on this machine")
        return 77
    if v.returncode != 0:
        print(f"SKIP: the docker CLI has no compose plugin ({(v.stderr or v.stdout).strip()})")
        return 77
    p = run(["docker", "compose", "-f", compose_path, "config", "-q"])
    if p.returncode != 0:
        print(f"FAIL {compose_path}: docker compose config: {p.stderr.strip()}")
        return 1
    print(f"ok   {compose_path}: valid ({v.stdout.strip()})")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("source_dir")
    ap.add_argument("build_dir")
    ap.add_argument("--dockerfile")
    ap.add_argument("--compose")
    ap.add_argument("--hosts")
    ap.add_argument("--compose-config", action="store_true")
    a = ap.parse_args()
    src = os.path.abspath(a.source_dir)
    df = a.dockerfile or os.path.join(src, "docker", "Dockerfile")
    cf = a.compose or os.path.join(src, "docker", "compose.yaml")
    hf = a.hosts or os.path.join(src, "docker", "hosts.yaml")
    if a.compose_config:
        return compose_config(cf)
    for p in (df, cf, hf, os.path.join(a.build_dir, "bin")):
        if not os.path.exists(p):
            print(f"FAIL {p}: missing")
            return 1
    stages = parse_dockerfile(df)
    if len(stages) < 2:
        print(f"FAIL {df}: {len(stages)} stage(s), not a build and a runtime stage")
        return 1
    image = Image(stages, src, os.path.abspath(a.build_dir))
    # The hosts file the image carries is docker/hosts.yaml of the context; a --hosts given here
    # stands in for it (a modified copy to check).
    if a.hosts:
        for st in stages:
            st.copies = [(f, [os.path.relpath(hf, src) if s == "docker/hosts.yaml" and f is None else s
                              for s in srcs], d, l) for f, srcs, d, l in st.copies]
    try:
        compose = yaml.safe_load(open(cf, encoding="utf-8")) or {}
        ok(f"{cf}: parses as YAML")
    except yaml.YAMLError as e:
        print(f"FAIL {cf}: not YAML: {e}")
        return 1
    try:
        yaml.safe_load(open(hf, encoding="utf-8"))
    except yaml.YAMLError as e:
        print(f"FAIL {hf}: not YAML: {e}")
        return 1
    check_runtime_libraries(df, image, stages[-1], compose)
    check_compose(cf, compose, hf, image, stages[-1], df)
    check_build_stage(df, image, stages)
    if failures:
        print(f"\n{len(failures)} check(s) failed:")
        for f in failures:
            print("  " + f)
        return 1
    print("\nall checks hold")
    return 0


if __name__ == "__main__":
    sys.exit(main())
