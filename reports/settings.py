"""How finely a paper run samples: `PaperSettings`, the full run or the quick one for tests."""
from dataclasses import dataclass


@dataclass(frozen=True)
class PaperSettings:
    """Resolution of the run.

    Attributes
    ----------
    quick : bool
        Coarse grids and small panels (for tests); the committed report uses the full run.
    panel : int
        Pixels per character panel.
    supersample : int
    grid_step : float
        Degrees between views of the yaw x pitch grids (distortion statistics, anchor sweeps).
    field_step : float
        Degrees between samples of the weight-field heat maps.
    roll_step : float
        Degrees between views of the roll sweeps.
    bake_step : float
        Degrees between cells of the exporter's grid for Table 1 (10 is the default grid).
    bake_repeats : int
        Exports per sample; Table 1 gives the fastest (the machine is shared).
    """

    quick: bool = False
    panel: int = 220
    supersample: int = 2
    grid_step: float = 10.0
    field_step: float = 2.0
    roll_step: float = 1.0
    bake_step: float = 10.0
    bake_repeats: int = 2

    @classmethod
    def make(cls, quick: bool) -> "PaperSettings":
        """The quick run (coarse, for tests) when `quick`, else the full run."""
        if quick:
            return cls(quick=True, panel=120, supersample=1, grid_step=30.0, field_step=10.0, roll_step=5.0,
                       bake_step=45.0, bake_repeats=1)
        return cls()
