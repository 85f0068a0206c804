//! The small ray tracer of the image experiments.
