# Scenario stage: one job per (env, scenario) choosing each member's checkpoint by the
# scenario's rule (similar | differ | fixed); see picker/scenarios/build.py. A fixed scenario's
# input is exactly its members' summaries (trained runs and/or external sub-policies).


rule scenarios:
    input:
        STAGES.scenario_summaries,
    output:
        SCENARIO_JSON,
    params:
        rule=STAGES.scenario_rule,
        args=STAGES.scenario_args,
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
