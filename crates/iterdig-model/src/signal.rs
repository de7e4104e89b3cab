//! Offline signal processing (placeholder, being written).
