# Baselines stage: what pickers are judged against, on the same final-evaluation episodes as
# the pickers of the same run seed (picker/baselines/evaluate.py).
#
# The first wave's seeds (picker.seeds) run every member alone and every term's random picker of a scenario in one
# job (baselines_batch: picker/baselines/batch.py, the same bytes as one job each), so ten-episode baselines do not
# each pay a process's start-up; a later audit wave's seeds run one job a baseline (baselines_member,
# baselines_random_picker), as that wave asks for only some of them. STAGES.baseline_seed_values splits the seeds.
BATCH_SEEDS, SINGLE_SEEDS = STAGES.baseline_seed_values()

for _rule, _scenarios, _members in STAGES.baseline_batches():
    # named outputs (snakemake --lint refuses {output[i]}): m0, m1, ... the members', t0, t1, ... the terms'
    _outs = {f"m{i}": f"{MEMBER_DIR}/final.json".replace("{member}", m) for i, m in enumerate(_members)}
    _outs |= {f"t{i}": f"{RANDOM_PICKER_DIR}/final.json".replace("{term}", str(k)) for i, k in enumerate(CONFIG.terms)}

    rule:
        name:
            _rule
        input:
            scenario=SCENARIO_JSON,
        output:
            **_outs,
        wildcard_constraints:
            scenario=_alternatives(_scenarios),
            seed=_alternatives(BATCH_SEEDS),
        # the loop's values (_members) reach the command through params, bound here: the shell string is formatted
        # when a job runs, when _members holds the last batch's members (a similar of 2 members beside a differ
        # of 3 formatted the differ's {output.m2})
        params:
            members=" ".join(_members),
            member_outs=lambda wildcards, output, n=len(_members): " ".join(getattr(output, f"m{i}") for i in range(n)),
            final_episodes=EVAL.final_episodes,
            final_seed=EVAL.final_seed,
        log:
            log_path(_rule, "{env}/{scenario}/seed{seed}"),
        benchmark:
            bench_path(_rule, "{env}/{scenario}/seed{seed}")
        conda:
            "../envs/picker.yaml"
        threads: 1
        resources:
            runtime=STAGES.batch_runtime,
            mem_mb=1500,
            cpus_per_task=1,
        shell:
            "python -m picker baselines batch --env {wildcards.env} --scenario {input.scenario} --seed {wildcards.seed}"
            " --members {params.members} --member-outs {params.member_outs}"
            f" --terms {' '.join(map(str, CONFIG.terms))}"
            f" --term-outs {' '.join(f'{{output.t{i}}}' for i in range(len(CONFIG.terms)))}"
            " --final-episodes {params.final_episodes} --final-seed {params.final_seed} > {log} 2>&1"


rule baselines_member:
    input:
        scenario=SCENARIO_JSON,
    output:
        f"{MEMBER_DIR}/final.json",
    wildcard_constraints:
        seed=_alternatives(SINGLE_SEEDS),
    params:
        final_episodes=EVAL.final_episodes,
        final_seed=EVAL.final_seed,
    log:
        log_path("baselines_member", "{env}/{scenario}/member-{member}/seed{seed}"),
    benchmark:
        bench_path("baselines_member", "{env}/{scenario}/member-{member}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STAGES.baseline_runtime,
        mem_mb=1500,
        cpus_per_task=1,
    shell:
        "python -m picker baselines member --env {wildcards.env} --scenario {input.scenario}"
        " --member {wildcards.member} --seed {wildcards.seed} --final-episodes {params.final_episodes}"
        " --final-seed {params.final_seed} --out {output} > {log} 2>&1"


rule baselines_random_picker:
    input:
        scenario=SCENARIO_JSON,
    output:
        f"{RANDOM_PICKER_DIR}/final.json",
    wildcard_constraints:
        seed=_alternatives(SINGLE_SEEDS),
    params:
        final_episodes=EVAL.final_episodes,
        final_seed=EVAL.final_seed,
    log:
        log_path("baselines_random_picker", "{env}/{scenario}/random/k{term}/seed{seed}"),
    benchmark:
        bench_path("baselines_random_picker", "{env}/{scenario}/random/k{term}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STAGES.baseline_runtime,
        mem_mb=1500,
        cpus_per_task=1,
    shell:
        "python -m picker baselines random-picker --env {wildcards.env} --scenario {input.scenario}"
        " --term {wildcards.term} --seed {wildcards.seed} --final-episodes {params.final_episodes}"
        " --final-seed {params.final_seed} --out {output} > {log} 2>&1"


rule baselines_random_actions:
    output:
        f"{RANDOM_ACTIONS_DIR}/final.json",
    params:
        final_episodes=EVAL.final_episodes,
        final_seed=EVAL.final_seed,
    log:
        log_path("baselines_random_actions", "{env}/seed{seed}"),
    benchmark:
        bench_path("baselines_random_actions", "{env}/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STAGES.baseline_runtime,
        mem_mb=1000,
        cpus_per_task=1,
    shell:
        "python -m picker baselines random-actions --env {wildcards.env} --seed {wildcards.seed}"
        " --final-episodes {params.final_episodes} --final-seed {params.final_seed} --out {output} > {log} 2>&1"


# The oracle of a fixed scenario with `oracle: true`: members[i] while the observation's indicator
# shows condition i (picker/baselines/evaluate.py), on the same final episodes as the pickers; its first
# evaluation.trace_episodes episodes step by step in trace.npz, as a picker's.
rule baselines_oracle:
    input:
        scenario=SCENARIO_JSON,
    output:
        final=f"{ORACLE_DIR}/final.json",
        trace=f"{ORACLE_DIR}/trace.npz",
    params:
        final_episodes=EVAL.final_episodes,
        final_seed=EVAL.final_seed,
        trace_episodes=EVAL.trace_episodes,
    log:
        log_path("baselines_oracle", "{env}/{scenario}/oracle/seed{seed}"),
    benchmark:
        bench_path("baselines_oracle", "{env}/{scenario}/oracle/seed{seed}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=STAGES.baseline_runtime,
        mem_mb=1500,
        cpus_per_task=1,
    shell:
        "python -m picker baselines oracle --env {wildcards.env} --scenario {input.scenario}"
        " --seed {wildcards.seed} --final-episodes {params.final_episodes}"
        " --final-seed {params.final_seed} --trace-episodes {params.trace_episodes} --out {output.final} > {log} 2>&1"
