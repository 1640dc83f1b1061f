"""The belt's first-principles multibody model: derivation, simulation, linearization."""
