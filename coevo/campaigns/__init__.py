"""Campaigns: claims that replicate by construction (docs/campaigns.md). A campaign declares its
methods, tasks, budget, statistics, tuning seeds and held-out evaluation seeds
([`spec`][coevo.campaigns.spec]); [`tune`][coevo.campaigns.tune] gives every method the same
tuning budget; [`compare`][coevo.campaigns.compare] runs them on the held-out seeds and writes
the claims."""
