# picker-bench: sub-policies -> scenarios -> pickers (+ baselines) -> statistics -> report.
# Run: snakemake --cores 2 [--configfile config/smoke.yaml]. Stages live in workflow/rules/.

from snakemake.utils import min_version, validate

from picker.config import check_config, coerce_config

min_version("9.0")


# The default config, unless --configfile names another: Snakemake would otherwise merge the
# two, and a smaller config (fewer scenarios, variants) would inherit the default's entries.
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


# --config values arrive as strings inside lists and mappings: type them as the schema says first,
# then check everything (schema, env specs, budgets, scenarios) with errors that name the key, the
# value and what is accepted, before any job (picker/config.py); validate() then fills the schema's defaults.
coerce_config(config)
check_config(config)
validate(config, "workflow/schemas/config.schema.yaml")


envvars:
    "PATH",


include: "workflow/rules/common.smk"
include: "workflow/rules/config.smk"
include: "workflow/rules/subpolicies.smk"
include: "workflow/rules/imports.smk"
include: "workflow/rules/scenarios.smk"
include: "workflow/rules/pickers.smk"
include: "workflow/rules/baselines.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        all_targets(),
