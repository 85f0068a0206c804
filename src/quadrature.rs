//! Adaptive quadrature for reference densities.
