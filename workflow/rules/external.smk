# External sub-policy stage: one job per (env, external entry). Verifies the files the config
# names (sha256 before anything is unpickled), converts them to an SB3 2.x policy.zip (+
# normalization.npz) and re-evaluates it; see picker/external/run.py and docs/results-layout.md.

# ---- helpers of this stage (no lambdas in rules) ----
from picker.external.sources import parse_entry as _parse_external_entry

EXTERNAL_TOLERANCE = (config.get("external") or {}).get("tolerance")


def external_index(wildcards):
    """Position of the entry named ``{name}`` in ``external.subpolicies`` (for messages)."""
    return [e["name"] for e in EXTERNAL].index(wildcards.name)


def external_entry_json(wildcards):
    """The config entry of ``{name}``, as JSON for ``python -m picker import --entry-json``."""
    return json.dumps(EXTERNAL[external_index(wildcards)], sort_keys=True)


def external_source_files(wildcards):
    """The files the entry opens (model zip, zoo config.yml, normalisation file), so Snakemake
    reports a missing one before any job runs and reruns the import when one changes."""
    entry = _parse_external_entry(EXTERNAL[external_index(wildcards)], external_index(wildcards),
                                  SPECS[wildcards.env].id)
    return [str(p) for p in entry.files.values()]


def external_tolerance_arg(wildcards):
    return "" if EXTERNAL_TOLERANCE is None else f"--tolerance {float(EXTERNAL_TOLERANCE)}"


def import_runtime(wildcards):
    """Evaluation episodes at EVAL_FPS, plus a minute for loading and conversion."""
    seconds = EVAL["episodes"] * SPECS[wildcards.env].max_episode_steps / EVAL_FPS + 60
    return runtime_minutes(seconds)


rule import_subpolicy:
    input:
        external_source_files,
    output:
        summary=f"{EXTERNAL_DIR}/summary.json",
        policy=f"{EXTERNAL_DIR}/policy.zip",
        npz=f"{EXTERNAL_DIR}/evaluations.npz",
        csv=f"{EXTERNAL_DIR}/evaluations.csv",
    params:
        out=EXTERNAL_DIR,
        entry=external_entry_json,
        index=external_index,
        tolerance=external_tolerance_arg,
        episodes=EVAL["episodes"],
        eval_seed=EVAL.get("seed", 1000000),
    log:
        log_path("import_subpolicy", "{env}/{name}"),
    benchmark:
        bench_path("import_subpolicy", "{env}/{name}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=import_runtime,
        mem_mb=2000,
        cpus_per_task=1,
    shell:
        "python -m picker import --env {wildcards.env} --entry-json {params.entry:q} --index {params.index}"
        " --out {params.out} --episodes {params.episodes} --eval-seed {params.eval_seed} {params.tolerance}"
        " --threads {threads} > {log} 2>&1"
