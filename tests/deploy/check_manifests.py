#!/usr/bin/python3
"""Static check: the deployment files agree with the server binary.

Parses `balance-id-server --help` (flags, their environment variables,
default listen ports, grace period, health paths) and checks that
docker/Dockerfile, docker/compose.yaml and docker/k8s/*.yaml use only
flags and variables the server has, listen on the ports they publish and
probe, probe paths the server serves, wait longer than the server's grace
period before killing it, and that the Kubernetes objects point at each
other (Service/HPA/PDB -> Deployment). Prints one line per failed rule and
exits 1; run by ctest (label `deploy`).

  check_manifests.py REPO_DIR SERVER_BINARY
"""

import glob
import json
import os
import re
import subprocess
import sys

import yaml

errors = []


def check(ok, where, rule):
    if not ok:
        errors.append(f"{where}: {rule}")
    return ok


def parse_help(server):
    text = subprocess.run([server, "--help"], capture_output=True, text=True, timeout=30).stdout
    flags = {}  # name -> default (None when the help shows none)
    envs = set()
    for m in re.finditer(r"^  --([a-z0-9-]+)(?:\[=bool\]|=VALUE)?\n      (.*)\n      env (\w+)$", text, re.M):
        name, help_line, env = m.groups()
        default = re.search(r"\[([^\]]*)\]\s*$", help_line)
        flags[name] = default.group(1) if default else None
        envs.add(env)
    paths = set(re.findall(r"(/[a-z]+z|/metrics)\b", text))
    return text, flags, envs, paths


def port_of(addr):
    return int(addr.rsplit(":", 1)[1])


def flag_values(args, where, flags):
    """--name=value / --name value list -> {name: value}; unknown flags are errors."""
    values = {}
    i = 0
    while i < len(args):
        arg = str(args[i])
        m = re.match(r"^--([a-z0-9-]+)(?:=(.*))?$", arg)
        if check(m, where, f"argument '{arg}' is not a --flag"):
            name, value = m.groups()
            if check(name in flags, where, f"--{name} is not a balance-id-server flag (--help)"):
                if value is None and i + 1 < len(args) and not str(args[i + 1]).startswith("--"):
                    value = args[i + 1]
                    i += 1
                values[name] = value
        i += 1
    return values


def seconds(text):
    m = re.fullmatch(r"(\d+)(s|m)?", str(text))
    return int(m.group(1)) * (60 if m.group(2) == "m" else 1) if m else None


def healthcheck_target(command, where, paths):
    """(port, path) of a `/dev/tcp/127.0.0.1/PORT ... GET PATH` health command."""
    text = " ".join(command) if isinstance(command, list) else command
    m = re.search(r"/dev/tcp/127\.0\.0\.1/(\d+).*GET (/\S+) ", text)
    if check(m, where, "health check is not a GET on /dev/tcp/127.0.0.1/PORT"):
        return int(m.group(1)), m.group(2)
    return None, None


def main():
    repo, server = sys.argv[1], sys.argv[2]
    help_text, flags, envs, paths = parse_help(server)
    if not check(len(flags) >= 10 and {"rest-addr", "grpc-addr", "grace-seconds"} <= flags.keys(),
                 "balance-id-server --help", "could not parse the flag table"):
        print("\n".join(errors))
        return 1
    check({"/healthz", "/readyz", "/metrics"} <= paths, "balance-id-server --help",
          f"names the health paths /healthz, /readyz, /metrics (found {sorted(paths)})")
    default_rest, default_grpc = port_of(flags["rest-addr"]), port_of(flags["grpc-addr"])
    default_grace = int(flags["grace-seconds"])

    # --- Dockerfile -------------------------------------------------------
    where = "docker/Dockerfile"
    dockerfile = open(os.path.join(repo, "docker/Dockerfile")).read().replace("\\\n", " ")
    stages = re.split(r"^FROM ", dockerfile, flags=re.M)
    runtime = next((s for s in stages if re.match(r"\S+ AS runtime\b", s)), "")
    check(runtime, where, "has a stage `runtime`")
    cmd = re.search(r"^CMD (\[.*\])", runtime, re.M)
    cmd_flags = flag_values(json.loads(cmd.group(1)), where + " CMD", flags) if cmd else {}
    check(cmd, where, "runtime CMD is a JSON list of server flags")
    image_rest = port_of(cmd_flags.get("rest-addr", flags["rest-addr"]))
    image_grpc = port_of(cmd_flags.get("grpc-addr", flags["grpc-addr"]))
    exposed = {int(p) for line in re.findall(r"^EXPOSE (.*)$", runtime, re.M) for p in line.split()}
    check(exposed == {image_rest, image_grpc}, where,
          f"EXPOSE {sorted(exposed)} = the CMD's REST and gRPC ports {image_rest}, {image_grpc}")
    hc = re.search(r"^HEALTHCHECK .*?CMD (\[.*\])", runtime, re.M)
    if check(hc, where, "runtime has a HEALTHCHECK"):
        port, path = healthcheck_target(json.loads(hc.group(1)), where + " HEALTHCHECK", paths)
        check(port == image_rest, where, f"HEALTHCHECK port {port} = REST port {image_rest}")
        check(path in paths, where, f"HEALTHCHECK path {path} is served ({sorted(paths)})")
    volume = re.search(r'^VOLUME \["([^"]+)"\]', runtime, re.M)
    check(volume and cmd_flags.get("cache", "").startswith(volume.group(1) + "/"), where,
          "the CMD's --cache file is on the VOLUME")

    # --- compose ----------------------------------------------------------
    where = "docker/compose.yaml"
    compose = yaml.safe_load(open(os.path.join(repo, "docker/compose.yaml")))
    services = compose["services"]
    replicas = {n: s for n, s in services.items() if "balance-id:" in s.get("image", "")}
    check(len(replicas) >= 3, where, f"has >= 3 server replicas (found {len(replicas)})")
    for name, svc in replicas.items():
        w = f"{where} {name}"
        values = flag_values(svc.get("command", []), w, flags)
        rest, grpc = port_of(values.get("rest-addr", flags["rest-addr"])), port_of(values.get("grpc-addr", flags["grpc-addr"]))
        grace = int(values.get("grace-seconds", default_grace))
        stop = seconds(svc.get("stop_grace_period", "10s"))
        check(stop is not None and stop > grace, w, f"stop_grace_period {stop} s > --grace-seconds {grace}")
        port, path = healthcheck_target(svc.get("healthcheck", {}).get("test", ""), w + " healthcheck", paths)
        check(port == rest and path in paths, w, f"healthcheck GET {path} on {port}: a served path on the REST port {rest}")
        check("limits" in svc.get("deploy", {}).get("resources", {}), w, "has resource limits")
        if "token-file" in values:
            check(any(values["token-file"] == f"/run/secrets/{s}" for s in svc.get("secrets", [])), w,
                  "--token-file is one of the service's secrets")
        svc["_ports"] = (rest, grpc)
    lb = services.get("lb", {})
    targets = [str(a).split(":") for a in lb.get("command", [])]
    check(sorted(t[0] for t in targets) == sorted(replicas), where + " lb",
          f"balances exactly the replicas {sorted(replicas)}")
    for host, rest, grpc in targets:
        if host in replicas:
            check((int(rest), int(grpc)) == replicas[host]["_ports"], where + " lb",
                  f"{host}:{rest}:{grpc} = the replica's REST and gRPC ports {replicas[host]['_ports']}")
    check(re.search(r"\bgrpc_pass\b", open(os.path.join(repo, "docker/nginx/balance-id-lb.conf.in")).read()),
          "docker/nginx/balance-id-lb.conf.in", "passes gRPC with grpc_pass")

    # --- Kubernetes -------------------------------------------------------
    docs = []
    for path in sorted(glob.glob(os.path.join(repo, "docker/k8s/*.yaml"))):
        for doc in yaml.safe_load_all(open(path)):
            if doc and "kind" in doc and doc["kind"] != "Kustomization":
                docs.append((os.path.relpath(path, repo), doc))
    by_kind = {}
    for path, doc in docs:
        by_kind.setdefault(doc["kind"], []).append((path, doc))
    for kind in ["Deployment", "Service", "ConfigMap", "Secret", "HorizontalPodAutoscaler", "PodDisruptionBudget"]:
        check(kind in by_kind, "docker/k8s", f"has a {kind}")
    config = {k: v for _, d in by_kind.get("ConfigMap", []) for k, v in d.get("data", {}).items()}
    for key in config:
        check(key in envs, "docker/k8s ConfigMap", f"{key} is a balance-id-server environment variable (--help)")
    secrets = {d["metadata"]["name"]: d for _, d in by_kind.get("Secret", [])}
    for path, dep in by_kind.get("Deployment", []):
        w = f"{path} {dep['metadata']['name']}"
        pod = dep["spec"]["template"]
        labels = pod["metadata"]["labels"]
        check(dep["spec"]["selector"]["matchLabels"].items() <= labels.items(), w, "selector matches the pod labels")
        spec = pod["spec"]
        container = spec["containers"][0]
        values = flag_values(container.get("args", []), w + " args", flags)
        env = dict(config)
        env.update({e["name"]: e.get("value") for e in container.get("env", [])})
        for e in container.get("env", []):
            check(e["name"] in envs, w, f"env {e['name']} is a balance-id-server environment variable")

        def setting(flag):
            return values.get(flag, env.get("BALANCE_ID_" + flag.upper().replace("-", "_"), flags[flag]))
        rest, grpc = port_of(setting("rest-addr")), port_of(setting("grpc-addr"))
        ports = {p["name"]: p["containerPort"] for p in container.get("ports", [])}
        check(set(ports.values()) == {rest, grpc}, w, f"containerPorts {sorted(ports.values())} = REST {rest}, gRPC {grpc}")
        for probe_name in ["readinessProbe", "livenessProbe"]:
            probe = container.get(probe_name, {})
            if check("grpc" in probe, w, f"{probe_name} is a grpc probe (grpc.health.v1)"):
                check(probe["grpc"]["port"] == grpc, w, f"{probe_name} port {probe['grpc']['port']} = gRPC port {grpc}")
                service = probe["grpc"].get("service", "")
                check(service in ("", "balance.v1.BalanceService"), w,
                      f"{probe_name} service '{service}' is one the server reports health for")
            if "httpGet" in probe:
                check(probe["httpGet"]["path"] in paths and probe["httpGet"]["port"] in (rest, "rest"), w,
                      f"{probe_name} GET {probe['httpGet']['path']} is served on the REST port")
        grace = int(setting("grace-seconds"))
        pre_stop = container.get("lifecycle", {}).get("preStop", {}).get("exec", {}).get("command", [])
        pause = int(pre_stop[-1]) if pre_stop and pre_stop[-1].isdigit() else 0
        termination = spec.get("terminationGracePeriodSeconds", 30)
        check(termination > grace + pause, w,
              f"terminationGracePeriodSeconds {termination} > --grace-seconds {grace} + preStop pause {pause}")
        resources = container.get("resources", {})
        check("requests" in resources and "limits" in resources, w, "has resource requests and limits")
        mounts = {m["name"]: m["mountPath"] for m in container.get("volumeMounts", [])}
        volumes = {v["name"]: v for v in spec.get("volumes", [])}
        cache = setting("cache")
        check(any(cache.startswith(p + "/") for p in mounts.values()), w, f"--cache {cache} is on a mounted volume")
        token = setting("token-file")
        if token:
            vol = next((n for n, p in mounts.items() if token.startswith(p + "/")), None)
            secret = volumes.get(vol, {}).get("secret", {}).get("secretName")
            check(secret in secrets and os.path.basename(token) in secrets[secret].get("stringData", secrets[secret].get("data", {})),
                  w, f"--token-file {token} is a key of a Secret volume")
        for spath, svc in by_kind.get("Service", []):
            ws = f"{spath} {svc['metadata']['name']}"
            check(svc["spec"]["selector"].items() <= labels.items(), ws, "selects the Deployment's pods")
            for p in svc["spec"]["ports"]:
                t = p.get("targetPort", p["port"])
                check(t in ports or t in ports.values(), ws, f"targetPort {t} is a container port")
        for kind in ["HorizontalPodAutoscaler", "PodDisruptionBudget"]:
            for kpath, obj in by_kind.get(kind, []):
                if kind == "HorizontalPodAutoscaler":
                    ref = obj["spec"]["scaleTargetRef"]
                    check(ref["kind"] == "Deployment" and ref["name"] == dep["metadata"]["name"], kpath,
                          "scales the Deployment")
                    check(obj["spec"]["minReplicas"] >= 2, kpath, "minReplicas >= 2 (the PDB needs a spare)")
                else:
                    check(obj["spec"]["selector"]["matchLabels"].items() <= labels.items(), kpath,
                          "selects the Deployment's pods")

    if errors:
        print("\n".join("FAIL: " + e for e in errors))
        return 1
    print(f"ok: Dockerfile, compose and {len(docs)} Kubernetes objects agree with balance-id-server --help "
          f"({len(flags)} flags; REST {default_rest}, gRPC {default_grpc}; paths {sorted(paths)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
