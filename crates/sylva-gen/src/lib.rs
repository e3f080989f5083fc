//! Scene generators (in progress).
