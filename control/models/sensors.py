"""The pressure sensors of a logged experiment: Gaussian noise and the ADC's quantisation (assumed).

A lab logs what its transducers and ADC give, not the plant's pressure::

    p_read = z + q round((p + v - z) / q),     v ~ N(0, sigma^2)

Defaults (assumptions, stated where they are used): ``sigma`` = 2 kPa RMS (a 0-1 MPa industrial
transducer at 0.25 % full scale with its amplifier's noise), ``q`` = 1 MPa / 4096 = 244 Pa (a 12-bit
input over the transducer's range), ``z`` = 0 (the reading of count 0). A converter whose count 0 is
not 0 Pa has its grid shifted: the rig's 0.5-4.5 V transducer on a 10-bit 0-5 V input reads
``z = -125 kPa`` at count 0 with ``q = 5 MPa / 4092 = 1222 Pa`` (docs/rig/protocol.md). Seeded, so a log
is reproducible from its provenance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hea_core.errors import ParameterError

#: 12-bit ADC over a 0-1 MPa transducer (Pa per count)
QUANTUM_12BIT_1MPA = 1e6 / 4096


@dataclass(frozen=True)
class PressureSensor:
    """Noise (Pa RMS), quantisation step (Pa) and the reading of count 0 (Pa) of a pressure sensor;
    ``seed`` of its noise."""

    noise_Pa: float = 2e3
    quantum_Pa: float = QUANTUM_12BIT_1MPA
    seed: int = 0
    zero_Pa: float = 0.0

    def validate(self) -> PressureSensor:
        for name in ("noise_Pa", "quantum_Pa"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(name, v, ">= 0 Pa")
        if not math.isfinite(self.zero_Pa):
            raise ParameterError("zero_Pa", self.zero_Pa, "finite (Pa)")
        return self

    def read(self, p_Pa, rng: np.random.Generator | None = None) -> np.ndarray:
        """What the sensor logs for the true pressures ``p_Pa`` (Pa)."""
        self.validate()
        rng = rng if rng is not None else np.random.default_rng(self.seed)
        p = np.asarray(p_Pa, dtype=float)
        if self.noise_Pa > 0:
            p = p + rng.normal(0.0, self.noise_Pa, p.shape)
        if self.quantum_Pa > 0:
            z = self.zero_Pa
            p = z + self.quantum_Pa * np.round((p - z) / self.quantum_Pa)
        return p

    def to_dict(self) -> dict:
        return {"noise_Pa": self.noise_Pa, "quantum_Pa": self.quantum_Pa, "zero_Pa": self.zero_Pa, "seed": self.seed}
