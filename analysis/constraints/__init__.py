"""The constraints stage: contact states (``analysis.common.contact_states``), their streaming reduction into
constraint observables (``reduction``), percolation and the contact network's structure (rattlers)."""
