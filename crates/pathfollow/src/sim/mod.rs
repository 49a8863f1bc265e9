//! The sampled-data simulator. (being written)
