"""Batch studies: many recordings of many actuators and conditions in one process, pooled per group."""
