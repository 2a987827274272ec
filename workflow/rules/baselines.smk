# Baselines stage: what pickers are judged against, on the same final-evaluation episodes as
# the pickers of the same run seed (picker/baselines/evaluate.py).


rule baselines_member:
    input:
        scenario=SCENARIO_JSON,
    output:
        f"{MEMBER_DIR}/final.json",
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
