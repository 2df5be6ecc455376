# Co-evolution as in Table 5 of the paper: the schema's defaults (GAConf in
# coevo/config/schema.py). A file of your own beside this one (ga=NAME) sets what differs.
{}
