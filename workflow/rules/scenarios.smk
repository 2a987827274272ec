# Scenario stage: one job per (env, scenario) choosing each member's checkpoint by the
# scenario's rule (similar | differ | fixed); see picker/scenarios/build.py. A fixed scenario's
# input is exactly its members' summaries (trained runs and/or external sub-policies).

from picker.workflow import PickerStage

# Per-job functions of the scenario, picker and baseline rules (picker/workflow.py).
PICKER_STAGE = PickerStage(
    scenarios=SCENARIOS,
    algos=ALGOS,
    variants=VARIANTS,
    specs=SPECS,
    budget=BUDGET,
    budget_overrides=BUDGET_OVERRIDES,
    evaluation=EVAL,
    subpolicy_summaries=subpolicy_summaries,
    external_summaries=external_summaries,
    external_names=[e["name"] for e in EXTERNAL],
    archs=ARCHS,
    seeds=SEEDS,
    subpolicy_envs=SUBPOLICY_ENVS,
)
EXPECTED_SECONDS.update(
    pickers=PICKER_STAGE.picker_seconds,
    baselines_member=PICKER_STAGE.baseline_seconds,
    baselines_random_picker=PICKER_STAGE.baseline_seconds,
    baselines_random_actions=PICKER_STAGE.baseline_seconds,
    baselines_oracle=PICKER_STAGE.baseline_seconds,
)


rule scenarios:
    input:
        PICKER_STAGE.scenario_summaries,
    output:
        SCENARIO_JSON,
    params:
        rule=PICKER_STAGE.scenario_rule,
        args=PICKER_STAGE.scenario_args,
    log:
        log_path("scenarios", "{env}/{scenario}"),
    benchmark:
        bench_path("scenarios", "{env}/{scenario}")
    conda:
        "../envs/picker.yaml"
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
        cpus_per_task=1,
    shell:
        "python -m picker scenarios --name {wildcards.scenario} --rule {params.rule} {params.args}"
        " --summaries {input} --out {output} > {log} 2>&1"
