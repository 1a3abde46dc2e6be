"""Input and output: TOML configs and self-describing netCDF files, written atomically."""

from .atomic import atomic_path, deferred_interrupts, remove_stale_temporaries
from .config import MAX_CONFIG_BYTES, load_config, parse_config
from .netcdf import checksum_matches, open_simulation, write_netcdf
from .output import OutputLock, check_output_dir, check_output_file, is_own_file

__all__ = [
    "atomic_path", "deferred_interrupts", "remove_stale_temporaries", "MAX_CONFIG_BYTES", "load_config",
    "parse_config", "write_netcdf", "open_simulation", "checksum_matches", "OutputLock", "check_output_file",
    "check_output_dir", "is_own_file",
]
