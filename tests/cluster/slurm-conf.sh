# Sourced by tests/cluster/slurm-up.sh (which writes the test cluster's config) and slurm-down.sh (which removes it):
# where the config is, the line that marks it as the tests' own, and whether the config there is.
CONF=/etc/slurm/slurm.conf
MARKER="# written by picker-bench tests/cluster/slurm-up.sh"
conf_is_ours() { [ -f "$CONF" ] && grep -qF "$MARKER" "$CONF"; }
