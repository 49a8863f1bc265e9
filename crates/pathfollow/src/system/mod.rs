//! Mechanical systems: models and plants (Chapter 2). (being written)
