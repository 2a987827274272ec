# picker-bench: sub-policies -> scenarios -> pickers (+ baselines) [-> audit, in waves] -> statistics -> report
# [+ videos: target `videos`, or report.videos: true].
# Run: snakemake --cores 2 [--configfile config/smoke.yaml]. Stages live in workflow/rules/.

from snakemake.utils import min_version

from picker.config import load_config
from picker.runaccount import on_success

min_version("9.0")


# The default config, unless --configfile names another: Snakemake would otherwise merge the
# two, and a smaller config (fewer scenarios, variants) would inherit the default's entries.
if not workflow.overwrite_configfiles:

    configfile: "config/config.yaml"


# Once, before any job (picker/config.py): type the --config strings as the schema says, run the schema
# (workflow/schemas/config.schema.yaml) filling its defaults into `config` as Snakemake's validate() would,
# check env specs, budgets, external entries and scenarios with errors that name the key, the value and
# what is accepted, and build the typed config every rule file reads through common.smk.
CONFIG = load_config(config)


envvars:
    "PATH",


include: "workflow/rules/common.smk"
include: "workflow/rules/config.smk"
include: "workflow/rules/subpolicies.smk"
include: "workflow/rules/imports.smk"
include: "workflow/rules/scenarios.smk"
include: "workflow/rules/pickers.smk"
include: "workflow/rules/baselines.smk"
include: "workflow/rules/audit.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/videos.smk"


rule all:
    default_target: True
    input:
        STAGES.all_targets(),


# When a run succeeds, print where its time went (picker/runaccount.py over the log Snakemake passes as `log`;
# tools/run_accounting.py prints the same for any run). It never fails the run: an error is one line.
onsuccess:
    on_success(log, cores=workflow.resource_settings.cores)
