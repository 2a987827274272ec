"""Import sub-policies trained elsewhere (issue 6): SB3 1.x/2.x zips and rl-baselines3-zoo run folders.

The import stage turns every external policy named in the config into the project's own
format (``results/{env}/external/{name}/``: an SB3 2.x ``policy.zip``, ``normalization.npz``,
``summary.json``), so that the picker stage never opens a foreign file.

Security model (docs/reusing-policies.md):

* only files named in the config are opened (for a zoo folder: the model zip, ``<env>/config.yml``
  and ``<env>/vecnormalize.pkl`` inside the named folder);
* every file's sha256 is recorded, and an expected sha256 given in the config is checked
  *before* anything is parsed, unpickled or ``torch.load``-ed;
* zips are read without unpickling: ``data`` as JSON (its cloudpickled entries are never
  decoded; their human-readable copies are), the weights with ``torch.load(weights_only=True)``;
* ``vecnormalize.pkl`` is unpickled by a restricted unpickler that builds only numpy arrays and
  inert records, so a pickle naming any other callable is refused;
* zoo ``config.yml`` is read with a safe YAML loader that understands only the
  ``collections.OrderedDict`` tag the zoo writes.
"""
