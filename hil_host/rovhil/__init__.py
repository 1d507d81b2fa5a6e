"""Host-side tools for the ROV HSMC firmware.

Modules:
    metrics   tracking metrics of the paper (Eqs. 44-46) on logged runs
"""

__version__ = "0.1.0"
