import numpy as np
import pytest

from visp_active import PaperExperiment, Scenario


@pytest.fixture(scope="session")
def paper():
    """The paper's experiment on the default scenario, run once for the session."""
    return PaperExperiment().run()


def random_scene(rng: np.random.Generator, n: int = 4):
    """Normalized features, inverse depths (0.7..2.5 1/m) and a twist of moderate speed."""
    s = rng.uniform(-0.4, 0.4, 2 * n)
    chi = rng.uniform(0.7, 2.5, n)
    u = rng.uniform(-0.5, 0.5, 6)
    return s, chi, u
