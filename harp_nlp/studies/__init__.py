"""What a designer runs on top of the solvers: optimal tensions, tension sweeps, the force
envelope, sensitivities, validation against measurements, the benchmark and the figures."""
