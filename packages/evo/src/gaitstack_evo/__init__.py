"""gaitstack-evo: derivative-free gait optimisation behind one ask/tell interface."""
