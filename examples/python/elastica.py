"""The paper's elastica problem from a cold start, with the six-panel figure.

    python3 examples/python/elastica.py [FIGURE.png]
"""
import sys

import nauplius

extremal = nauplius.shoot(case="elastica")
print(f"{extremal.status}: energy {extremal.energy:.10g} (paper 54.311), "
      f"residual {extremal.residual:.2e}, {len(extremal.extremals)} distinct extremals")
figure = sys.argv[1] if len(sys.argv) > 1 else "elastica_python.png"
nauplius.plot(extremal, figure)
print(f"figure written to {figure}")
sys.exit(0 if extremal.converged else 1)
