//! Moving frames along a curve (E3, Remark 4.1.2, (4.8), (4.11)). (being written)
