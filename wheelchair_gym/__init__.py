"""wheelchair_gym: trajectory-tracking benchmark for electric wheelchairs and DDMRs.

Importing the package registers the gymnasium ids listed in :data:`wheelchair_gym.envs.ENV_IDS`.
"""

__version__ = "0.1.0"

from wheelchair_gym import kernel_cache as _kernel_cache

# First: numba fixes a kernel's cache when the kernel is decorated, i.e. when its module is
# imported (docs/architecture.md, "The compiled-kernel cache").
_kernel_cache.install()

from wheelchair_gym import envs as _envs  # noqa: E402,F401  (registers the env ids)
