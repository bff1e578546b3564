# Shared helpers of the rules: paths, version parameters, logging.
# A rule whose output depends on model code takes `version=model_version(<components>)`
# (components and when to bump them: docs/versions.md).

from mooredsim.versions import model_version

RESULTS = config["results_dir"]


def res(*parts):
    """Path under the results directory."""
    return os.path.join(RESULTS, *parts)


def summary(stage):
    return res("summary", f"{stage}.json")


def log_path(*parts):
    return os.path.join(RESULTS, "logs", *parts)
