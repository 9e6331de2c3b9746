"""Pipelines that produce the study's figures and tables (`dt-drake experiment NAME`)."""
